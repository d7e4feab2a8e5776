"""The CLI: outputs of a run, and one-line errors with exit code 2 on bad input."""
import json
import os

import pytest

from conftest import require_extras
from fxsmc.cli import main
from fxsmc.engines.trace import COLUMNS

BAD = [
    (["simulate", "--scenario", "nope", "--out", "{d}"], "unknown scenario"),
    (["simulate", "--scenario", "example1-case1", "--controller", "pid", "--out", "{d}"],
     "invalid choice"),
    (["simulate", "--scenario", "example1-case1", "--set", "foo=1", "--out", "{d}"],
     "unknown parameter 'foo'"),
    (["simulate", "--scenario", "example1-case1", "--set", "k3=abc", "--out", "{d}"],
     "k3 = 'abc': not a number"),
    (["simulate", "--scenario", "example1-case1", "--set", "sigma=1.5", "--out", "{d}"],
     "sigma = 1.5: must be in (0, 1)"),
    (["simulate", "--scenario", "example1-case1", "--set", "lambda1=0", "--out", "{d}"],
     "lambda1 = 0.0: must be finite and > 0"),
    (["simulate", "--scenario", "example1-case1", "--set", "input_gain=0", "--out", "{d}"],
     "input_gain"),
    (["simulate", "--scenario", "example1-case1", "--step", "0", "--out", "{d}"],
     "step = 0.0"),
    (["simulate", "--scenario", "example1-case1", "--stop", "-1", "--out", "{d}"],
     "stop = -1.0"),
    (["simulate", "--scenario", "example1-case1", "--set", "lambda1", "--out", "{d}"],
     "expected NAME=VALUE"),
    (["simulate", "--scenario", "example1-case1"], "--out"),
    (["frobnicate"], "invalid choice"),
    (["simulate", "--scenario", "example1-case1", "--controller-fmu", "native", "--out",
      "{d}"], "--controller-fmu needs an FMU engine"),
    (["simulate", "--scenario", "example1-case1", "--engine", "libcosim", "--controller-fmu",
      "fmi3", "--out", "{d}"], "libcosim runs FMI 2.0 FMUs only"),
    # a row of the arm's components: the single-link loop has nothing to apply it to
    (["simulate", "--scenario", "example1-case1", "--set", "m1=3", "--out", "{d}"],
     "m1: no component of ClosedLoop (the single-link loop) has it"),
    (["simulate", "--scenario", "example1-case1", "--set", "tau1_max=5", "--out", "{d}"],
     "tau1_max: no component of ClosedLoop"),
]


def test_a_scenario_holds_the_single_link_loops_rows_only(capsys):
    """`fxsmc scenarios --show` lists the loop's rows (its models' and the simulation's), no
    arm or torque row."""
    from fxsmc import parameters, scenarios
    from fxsmc.fmi import systems
    loop = {p.name for m in systems.CLOSED_LOOP.components.values() for p in m.rows}
    values = scenarios.values("example1-case1")
    assert set(values) == loop | {"step", "stop"}
    assert {parameters.BY_NAME[n].component for n in values} == set(parameters.SINGLE_LINK)
    assert main(["scenarios", "--show", "example1-case1"]) == 0
    shown = {line.split()[0] for line in capsys.readouterr().out.splitlines()[2:-1]}
    assert shown == set(values) and "m1" not in shown and "m1_nominal" not in shown


@pytest.mark.parametrize("argv,message", BAD)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    out = tmp_path / "run"
    code = main([a.format(d=out) for a in argv])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()                       # nothing half-written


def test_simulate_writes_trace_metrics_plot(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", "example1-case1", "--stop", "1", "--out",
                 str(out)]) == 0
    with open(out / "trace.csv") as fh:
        header = fh.readline().strip()
        rows = fh.readlines()
    assert header == ",".join(COLUMNS)
    assert len(rows) == 1001 and rows[0].startswith("0.0,-1.0,0.0,")
    m = json.loads((out / "metrics.json").read_text())
    assert set(m) == {"IAE", "ISE", "peak_u", "u_total_variation", "settling_time",
                      "reach_time_S"}
    assert set(m["settling_time"]) == {"0.1", "0.05", "0.02", "0.001"}
    require_extras("matplotlib")     # the plot (without it: test_extras.py's core commands)
    assert (out / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(os.listdir(out)) == ["metrics.json", "plot.png", "trace.csv"]


def test_scenarios_and_show(capsys):
    assert main(["scenarios"]) == 0
    assert "example2-liu" in capsys.readouterr().out
    assert main(["scenarios", "--show", "example1-case2"]) == 0
    out = capsys.readouterr().out
    assert "q0" in out and " 2*" in out and "lambda1" in out


def test_bounds_reports_failed_conditions(capsys):
    assert main(["bounds"]) == 0
    out = capsys.readouterr().out
    assert "t_s    Thm 3.6          not guaranteed: needs lambda1*k2 = 0.4026 > sigma" in out
    assert main(["bounds", "--set", "gamma=50", "--set", "lambda1=5", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["T_max"]["guaranteed"] and rows["T_max"]["value"] > 0


def test_readme_parameter_table_is_current():
    from pathlib import Path

    from fxsmc.parameters import markdown_table
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    assert markdown_table() in readme, "run: fxsmc scenarios --markdown, paste into README"


def test_a_checkout_without_a_c_compiler_says_so_in_one_line(monkeypatch, tmp_path, capsys):
    """A build on first use (here: the FMU engine's SSP) on a machine with no compiler for
    any platform: one line naming the compilers, exit 1, no traceback, nothing built."""
    from fxsmc.fmi import build, platforms
    monkeypatch.setattr(platforms.Platform, "compiler", lambda self: None)
    monkeypatch.setattr(build, "DEFAULT_OUT", tmp_path / "build-out")
    for argv in (["simulate", "--scenario", "example1-case1", "--engine", "fmpy", "--out",
                  str(tmp_path / "o")], ["build"]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert "no C compiler found (any of gcc, x86_64-w64-mingw32-gcc" in err
    assert not (tmp_path / "build-out").exists() or not any((tmp_path / "build-out").iterdir())
