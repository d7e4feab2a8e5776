"""`fxsmc crosscheck --out DIR`: the controller FMU's FMI cross-check submission.

DIR/fmus/2.0/cs/linux64/fxsmc/<version>/FixedTimeSMC/ gets the FMU, `_in.csv` (the
controller's inputs recorded from the closed loop of example1-case1), `_ref.csv` (its
outputs when an importer feeds it those inputs), `_ref.opt` and a ReadMe, in the layout and
the rules that fmpy.cross_check.validate_vendor_repo checks. The FMU also carries the same
reference under extra/org.fmi-standard.fmi-ls-ref/, as the Reference FMUs ship theirs.

The reference is what fmpy's simulate_fmu records (outputs after each step, at t + h) and is
checked against the library, which computed the same u at t: an importer that reproduces it
reproduces the in-process simulator.
"""
import shutil
import zipfile
from pathlib import Path

import numpy as np

from fxsmc import __version__, scenarios
from fxsmc.engines import inprocess as simulate
from fxsmc.models import CONTROLLER

MODEL = "FixedTimeSMC"
SCENARIO = "example1-case1"
STOP = 3.0              # the transient and the disturbance's jump at t = 2 s, files < 1 MB
LAYER = "extra/org.fmi-standard.fmi-ls-ref"
INPUTS = [s.name for s in CONTROLLER.inputs]
OUTPUTS = [s.name for s in CONTROLLER.outputs]


def _csv(columns, data):
    lines = [",".join(columns)]
    lines += [",".join(f"{x:.17g}" for x in row) for row in zip(*data)]
    return "\n".join(lines) + "\n"


def reference_files(fmu):
    """{file name: text} of the _in.csv, _ref.csv and _ref.opt of `fmu`."""
    from fmpy import simulate_fmu
    values = scenarios.values(SCENARIO, stop=STOP)
    h = values["step"]
    tr = simulate.run(values)
    t = tr["time"]
    inputs = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    inputs["time"] = t
    for n in INPUTS:
        inputs[n] = tr[n]
    res = simulate_fmu(str(fmu), start_time=0.0, stop_time=STOP, step_size=h,
                       output_interval=h, input=inputs, output=OUTPUTS, validate=False)
    # fmpy records the outputs after each step at t + h: row k + 1 holds what the library
    # computed from the inputs at t_k. Anything else is a broken reference.
    for n in OUTPUTS:
        if not np.allclose(res[n][1:], tr[n][:-1], rtol=1e-12, atol=1e-12):
            raise AssertionError(f"the FMU's {n} differs from the library's")
    opt = (f"StartTime, 0.0\nStopTime, {STOP!r}\nStepSize, {h!r}\nRelTol, 1e-6\n")
    return {f"{MODEL}_in.csv": _csv(["time"] + INPUTS, [t] + [tr[n] for n in INPUTS]),
            f"{MODEL}_ref.csv": _csv(["time"] + OUTPUTS, [res["time"]] + [res[n] for n in OUTPUTS]),
            f"{MODEL}_ref.opt": opt}


README = """# FixedTimeSMC (fxsmc {version})

Fixed-time sliding-mode controller with a fixed-time disturbance observer (Chen & Krasnov,
2025, with the corrections documented by fxsmc), FMI 2.0 co-simulation. {kind}

- `{model}_in.csv`: the controller's inputs (q, qd, q_ref, qd_ref, qdd_ref, f, u_applied)
  recorded at every 1 ms step of the closed loop of the paper's Example 1, case 1, over
  {stop} s. Apply each row at its time, then step 1 ms.
- `{model}_ref.csv`: the outputs (u, S, e1, e2, d_hat) after each step, at its end time, as
  fmpy {fmpy} records them; equal to the in-process library to 1e-12.
- `{model}_ref.opt`: start and stop time, step size.

Compare with abs-tol 1e-6 on every output; the controller is a sampled-data system, so use
exactly the 1 ms communication step.
"""

MANIFEST = """<?xml version="1.0" encoding="UTF-8"?>
<fmiLayeredStandardManifest xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
  fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0"
  fmi-ls:fmi-ls-description="Reference result of this FMU in the FMI cross-check format:
  inputs, outputs and simulation options"/>
"""


def export(out, fmu, log=print):
    """Write the submission under `out` for the controller FMU `fmu`; returns its folder."""
    import fmpy
    folder = Path(out) / "fmus" / "2.0" / "cs" / "linux64" / "fxsmc" / __version__ / MODEL
    folder.mkdir(parents=True, exist_ok=True)
    log(f"crosscheck: reference result of {Path(fmu).name}")
    files = reference_files(fmu)
    target = folder / f"{MODEL}.fmu"
    shutil.copyfile(fmu, target)
    with zipfile.ZipFile(target, "a", zipfile.ZIP_DEFLATED) as z:
        for name, text in files.items():
            z.writestr(f"{LAYER}/{name}", text)
        z.writestr(f"{LAYER}/fmi-ls-manifest.xml", MANIFEST)
    for name, text in files.items():
        (folder / name).write_text(text)
    from fmpy import read_model_description
    python = read_model_description(str(fmu)).generationTool.startswith("PythonFMU")
    kind = ("Made with pythonfmu: the importing process must provide a Python 3 interpreter."
            if python else "Compiled C99 (binaries/linux64, and sources/ to build it "
            "elsewhere); it needs no Python.")
    (folder / "ReadMe.md").write_text(README.format(version=__version__, model=MODEL,
                                                    stop=STOP, fmpy=fmpy.__version__,
                                                    kind=kind))
    return folder
