"""`fxsmc validate`: the tube comparison, its verdicts, plots and input errors."""
import math

import numpy as np
import pytest

from fxsmc import scenarios
from fxsmc.cli import main
from fxsmc.engines import inprocess as simulate
from fxsmc.engines.trace import COLUMNS
from fxsmc.results import traces, validate


def write(path, t, **cols):
    traces.write_csv(path, dict(time=t, **cols), ["time", *cols])
    return path


def test_tube_tolerates_a_time_shift_up_to_time_tol(tmp_path):
    t_ref = np.arange(-100, 6384) * 1e-3          # the reference runs past both ends
    t = t_ref[100:-100]
    ref = write(tmp_path / "ref.csv", t_ref, y=np.sin(t_ref))
    res = write(tmp_path / "res.csv", t, y=np.sin(t - 0.01))       # 10 ms late
    ok, = validate.compare(res, ref, abs_tol=0, rel_tol=0, time_tol=0.0101)
    bad, = validate.compare(res, ref, abs_tol=0, rel_tol=0, time_tol=0.009)
    assert ok.passed and not bad.passed
    # the largest gap of a sine delayed by d is 2 sin(d/2) ~ d
    assert ok.max_abs_dev == pytest.approx(0.01, rel=1e-3)
    assert bad.worst == pytest.approx(0.001, rel=0.05)


def test_value_tolerance(tmp_path):
    t = np.linspace(0, 1, 101)
    ref = write(tmp_path / "ref.csv", t, y=np.ones_like(t))
    res = write(tmp_path / "res.csv", t, y=np.ones_like(t) + 1e-3)
    assert validate.compare(res, ref, abs_tol=1.1e-3, rel_tol=0)[0].passed
    assert validate.compare(res, ref, abs_tol=0, rel_tol=1.1e-3)[0].passed
    assert not validate.compare(res, ref, abs_tol=5e-4, rel_tol=4e-4)[0].passed


def test_validate_rejects_a_perturbed_gain_with_exit_1_and_a_plot(tmp_path, capsys):
    """A 2 % change of lambda1 is caught against the golden trace, with a PNG."""
    tr = simulate.run(scenarios.values("example1-case1", lambda1=3.06))
    res = tmp_path / "perturbed.csv"
    traces.write_csv(res, tr, COLUMNS)
    code = main(["validate", str(res), "--reference", "tests/reference/example1-case1.csv",
                 "--signals", "e1,u", "--abs-tol", "1e-4", "--rel-tol", "1e-3",
                 "--time-tol", "2e-3"])
    out = capsys.readouterr().out
    assert code == 1
    assert "e1         FAIL" in out and "signals: 0 within tolerance, 2 outside" in out
    png = tmp_path / "perturbed_e1_tube.png"
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_validate_accepts_the_unperturbed_run(tmp_path, capsys):
    res = tmp_path / "same.csv"
    traces.write_csv(res, simulate.run(scenarios.values("example1-case1")), COLUMNS)
    assert main(["validate", str(res), "--reference",
                 "tests/reference/example1-case1.csv", "--abs-tol", "1e-9", "--rel-tol",
                 "1e-9"]) == 0
    assert "signals: 9 within tolerance, 0 outside" in capsys.readouterr().out


@pytest.mark.parametrize("content,message", [
    ("", "empty file"),
    ("time,y\n0,1\n0.1,nan\n0.2,1\n", "column 'y' is not finite at row 3"),
    ("time,y\n0,1\n0.2,1\n0.1,1\n", "time is not increasing at row 4"),
    ("time,z\n0,1\n0.1,1\n", "headers differ"),
])
def test_bad_input_is_exit_2(tmp_path, capsys, content, message):
    ref = write(tmp_path / "ref.csv", np.array([0.0, 0.1]), y=np.array([1.0, 1.0]))
    res = tmp_path / "res.csv"
    res.write_text(content)
    assert main(["validate", str(res), "--reference", str(ref)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_per_signal_tolerances_file(tmp_path, capsys):
    """--tolerances: each signal its own abs/rel/time tolerance; the signals it names."""
    t = np.linspace(0, 1, 101)
    ref = write(tmp_path / "ref.csv", t, a=np.ones_like(t), b=np.sin(t))
    r = t[5:]                                   # the reference starts earlier
    res = write(tmp_path / "res.csv", r, a=np.ones_like(r) + 1e-3, b=np.sin(r - 0.02))
    tol = tmp_path / "tol.json"
    tol.write_text('{"signals": {"a": {"abs": 2e-3}, "b": {"time": 0.021}}}')
    assert main(["validate", str(res), "--reference", str(ref), "--tolerances",
                 str(tol)]) == 0
    assert "a          pass" in capsys.readouterr().out
    tol.write_text('{"signals": {"a": {"abs": 2e-3}, "b": {"time": 0.019}}}')
    assert main(["validate", str(res), "--reference", str(ref), "--tolerances", str(tol),
                 "--plots", str(tmp_path / "p")]) == 1
    out = capsys.readouterr().out
    assert "b          FAIL" in out and "(abs 0, rel 0, time 0.019 s)" in out
    assert main(["validate", str(res), "--reference", str(ref), "--tolerances", str(tol),
                 "--signals", "a"]) == 0


def test_a_signal_is_checked_from_its_start(tmp_path, capsys):
    """"start": the reference's times before it are not checked (a runner's start-up
    transient); a deviation at or after it still fails."""
    t = np.linspace(0, 2, 201)
    ref = write(tmp_path / "ref.csv", t, a=np.sin(t))
    res = write(tmp_path / "res.csv", t, a=np.sin(t) + np.where(t < 0.5, 0.1, 0.0))
    tol = tmp_path / "tol.json"
    tol.write_text('{"signals": {"a": {"abs": 1e-6, "start": 0.5}}}')
    assert main(["validate", str(res), "--reference", str(ref), "--tolerances",
                 str(tol)]) == 0
    assert "from t = 0.5 s)" in capsys.readouterr().out
    tol.write_text('{"signals": {"a": {"abs": 1e-6, "start": 0.48}}}')
    assert main(["validate", str(res), "--reference", str(ref), "--tolerances", str(tol),
                 "--plots", str(tmp_path / "p")]) == 1
    assert "0.1 outside the tube at t = 0.48 s" in capsys.readouterr().out


@pytest.mark.parametrize("text,message", [
    ("{", "not a tolerances file"),
    ('{"signals": {"a": {"abs": -1}}}', "abs = -1.0: must be finite and >= 0"),
    ('{"signals": {"a": {"start": -1}}}', "start = -1.0: must be finite and >= 0"),
    ('{"signals": {"a": {"abstol": 1}}}', "unknown keys ['abstol']"),
    ('{"signals": {}}', "no signal"),
])
def test_bad_tolerances_file_is_exit_2(tmp_path, capsys, text, message):
    t = np.linspace(0, 1, 11)
    ref = write(tmp_path / "ref.csv", t, a=t)
    tol = tmp_path / "tol.json"
    tol.write_text(text)
    assert main(["validate", str(ref), "--reference", str(ref), "--tolerances",
                 str(tol)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_tolerances_replace_the_single_ones(tmp_path, capsys):
    t = np.linspace(0, 1, 11)
    ref = write(tmp_path / "ref.csv", t, a=t)
    assert main(["validate", str(ref), "--reference", str(ref), "--abs-tol", "1",
                 "--tolerances", "x.json"]) == 2
    assert main(["validate", str(ref), "--reference", str(ref), "--signals", "b",
                 "--tolerances", "tests/reference/tolerances-jacobi.json"]) == 2
    assert "no tolerance for b" in capsys.readouterr().err
