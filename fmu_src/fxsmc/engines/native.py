"""The native engine: fxsmc.simulate.run's loop in C, one ctypes call per run (controller
model code of the native FMUs, the C plant and reference; fxsmc.native_engine). Its trace
equals the in-process one bit for bit."""
from ..native_engine import run  # noqa: F401  (the engine's entry point)
