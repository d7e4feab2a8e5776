"""The controller's FMI cross-check submission, checked by fmpy's own checker."""
import zipfile

import numpy as np
import pytest
from fmpy.cross_check.validate_vendor_repo import validate_repo
from fmpy.validation import validate_fmu

from conftest import fmu_key
from fxsmc import models, scenarios
from fxsmc.engines import inprocess as simulate
from fxsmc.results import crosscheck
from fxsmc.results import traces


@pytest.mark.parametrize("kind", ["native", "python"])
def test_submission_passes_fmpys_checker(fmus, tmp_path, kind):
    folder = crosscheck.export(tmp_path, fmus[fmu_key(models.CONTROLLER, kind)],
                               log=lambda s: None)
    assert folder == tmp_path / "fmus/2.0/cs/linux64/fxsmc/0.1.0/FixedTimeSMC"
    assert validate_repo(str(tmp_path)) == (1, 0, [])
    fmu = folder / "FixedTimeSMC.fmu"
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as z:               # the reference travels inside the FMU too
        for name in ("FixedTimeSMC_in.csv", "FixedTimeSMC_ref.csv", "FixedTimeSMC_ref.opt"):
            assert z.read(f"{crosscheck.LAYER}/{name}").decode() == (folder / name).read_text()
    # the reference row after the step from t_k holds the library's u at t_k
    ref = traces.read_csv(folder / "FixedTimeSMC_ref.csv")
    lib = simulate.run(scenarios.values("example1-case1", stop=crosscheck.STOP))
    np.testing.assert_allclose(ref["u"][1:], lib["u"][:-1], rtol=1e-12, atol=1e-12)
    inputs = traces.read_csv(folder / "FixedTimeSMC_in.csv")
    assert list(inputs) == ["time", "q", "qd", "q_ref", "qd_ref", "qdd_ref", "f", "u_applied"]
    assert (folder / "FixedTimeSMC_ref.opt").read_text().startswith("StartTime, 0.0\nStopTime, 3.0")


def test_checker_catches_a_wrong_column(fmus, tmp_path):
    folder = crosscheck.export(tmp_path, fmus[fmu_key(models.CONTROLLER, "native")],
                               log=lambda s: None)
    ref = folder / "FixedTimeSMC_ref.csv"
    ref.write_text(ref.read_text().replace("time,u,", "time,torque,", 1))
    _, _, problems = validate_repo(str(tmp_path))
    assert any("torque" in p for p in problems)
