"""From the model descriptors to FMUs and SSPs: the pythonfmu faces' base (face), both
modelDescription writers (model_description), the C header (c_header), the C FMUs for every
platform (native, platforms), reproducible archives (archive), the SSP (ssp), the native
engine's library (engine_library), the C host (host) and `fxsmc build` (build)."""
