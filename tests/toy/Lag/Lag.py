"""Lag: a test-only toy model, y' = (u - y) / tau, made exactly as a shipped model is (one
folder: this face with its descriptor, model.h and model.c over the glue's contract), to
show that a new model needs nothing else: tests/test_models.py builds its pythonfmu and C
FMUs through fxsmc.fmi.build.build_python and fxsmc.fmi.native.build_native.

A shipped model keeps its descriptor in fxsmc.models.MODELS and its rows in
fxsmc.parameters.TABLE; this one keeps both here, so that nothing in the package knows it."""
import math

from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import Model, Signal
from fxsmc.parameters import FINITE, POSITIVE, Parameter

LAG = Model(
    "Lag", "lag", "tests/toy/Lag", "First-order lag y' = (u - y)/tau, exact for u held",
    (Parameter("tau", "lag", 0.05, "time constant", "tau", "s", POSITIVE),
     Parameter("y0", "lag", 0.0, "initial output", "y0", "rad", FINITE)),
    inputs=(Signal("u", 0.0, "rad", "input, held over the step"),),
    outputs=(Signal("y", 0.0, "rad", "output at this communication point"),),
    header="lag_variables.h", outputs_initial="calculated")


class Lag(Fmi2Slave):
    descriptor = LAG

    def exit_initialization_mode(self):
        self.tau = self.table_values(LAG.rows)["tau"]
        self.y = self.y0

    def do_step(self, current_time, step_size):
        self.check_inputs(["u"], current_time)
        self.y = self.u + (self.y - self.u) * math.exp(-step_size / self.tau)
        return True
