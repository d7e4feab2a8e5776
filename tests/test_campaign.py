"""Campaigns: SPEC parsing, the run plan, Dask against serial, resume, failures, CLI errors."""
import csv
import math

import pytest

from conftest import require_extras
from fxsmc.campaigns import campaign
from fxsmc.cli import main


def test_specs():
    v = campaign.parse_vary("q0=1,2,5")
    assert v.values == (1.0, 2.0, 5.0)
    assert campaign.parse_vary("lambda1=lin:1:3:5").values == (1.0, 1.5, 2.0, 2.5, 3.0)
    logs = campaign.parse_vary("q0=log:1e-2:1e2:5").values
    assert logs == pytest.approx((1e-2, 1e-1, 1.0, 1e1, 1e2), rel=1e-12)
    assert campaign.parse_vary("q0=log:1:100:3:pm").values == pytest.approx(
        (1.0, -1.0, 10.0, -10.0, 100.0, -100.0))
    assert campaign.parse_vary("controller=proposed,li").values == ("proposed", "li")
    assert campaign.parse_vary("m=normal:1:0.1").dist == ("normal", 1.0, 0.1)
    assert campaign.parse_vary("m=uniform:0.7:1.3").dist == ("uniform", 0.7, 1.3)


@pytest.mark.parametrize("text,message", [
    ("nope=1,2", "unknown parameter 'nope'"),
    ("q0", "expected NAME=SPEC"),
    ("q0=lin:1:2", "expected lin:A:B:N"),
    ("q0=log:-1:2:3", "log needs A, B > 0"),
    ("q0=lin:0:1:2.5", "N must be a whole number"),
    ("sigma=0.5,1.5", "sigma = 1.5: must be in (0, 1)"),
    ("controller=pid", "must be one of proposed"),
    ("controller=normal:0:1", "a distribution needs a real parameter"),
    ("m=uniform:2:1", "uniform needs A <= B"),
    ("m=normal:1:x", "not a number"),
])
def test_bad_spec(text, message):
    with pytest.raises(campaign.SpecError, match=message.replace("(", r"\(").replace(")", r"\)")):
        campaign.parse_vary(text)


def test_plan_is_a_grid_times_seeded_samples():
    varies = [campaign.parse_vary("q0=1,2"), campaign.parse_vary("controller=proposed,li"),
              campaign.parse_vary("m=uniform:0.7:1.3")]
    plan = campaign.runs(varies, samples=3, seed=5)
    assert len(plan) == 2 * 2 * 3
    assert plan == campaign.runs(varies, samples=3, seed=5)        # seeded
    assert plan != campaign.runs(varies, samples=3, seed=6)
    assert all(0.7 <= r["m"] <= 1.3 for r in plan)
    assert [(r["q0"], r["controller"]) for r in plan[:4]] == [(1.0, "proposed")] * 3 + [
        (1.0, "li")]


VARIES = ["q0=-1,-0.5,0.5,2", "lambda1=2,4"]
FIXED = {"stop": 1.0}


def read(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.slow  # a Dask LocalCluster
def test_dask_gives_the_serial_rows_and_resume_skips_done_runs(tmp_path):
    varies = [campaign.parse_vary(v) for v in VARIES]
    rows = campaign.execute(tmp_path, "example1-case1", varies, FIXED, workers=2)
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    for i, plan in enumerate(campaign.runs(varies)):
        key = campaign.run_key(i, plan)
        mine = next(r for r in rows if r["run"] == key)
        serial = campaign.run_one("example1-case1", FIXED, plan)
        assert float(mine["IAE"]) == serial["IAE"] and float(mine["peak_u"]) == serial["peak_u"]
    # an interrupted campaign: the last three rows never arrived
    path = tmp_path / "runs.csv"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-3]))
    kept = lines[1:-3]
    rows = campaign.execute(tmp_path, "example1-case1", varies, FIXED, workers=1, resume=True)
    after = path.read_text().splitlines(keepends=True)
    assert after[1:len(kept) + 1] == kept                  # done rows untouched
    assert len(rows) == 8 and len({r["run"] for r in rows}) == 8   # nothing repeated


def test_count_runs_is_the_plans_length_and_the_plan_streams():
    varies = [campaign.parse_vary(v) for v in ("q0=lin:-1:1:7", "controller=proposed,li",
                                               "m=uniform:0.9:1.1")]
    assert campaign.count_runs(varies, samples=3) == len(campaign.runs(varies, 3)) == 42
    assert campaign.count_runs(varies[:2], samples=3) == 14     # no distribution: 1 sample
    assert list(campaign.iter_runs(varies, 3, seed=2)) == campaign.runs(varies, 3, seed=2)


@pytest.mark.slow  # a Dask LocalCluster
def test_the_native_engine_goes_to_dask_only_when_the_cores_would_save_a_clusters_start(
        tmp_path, monkeypatch):
    """The native engine runs on one core in the campaign's process; with a start that
    costs nothing (CLUSTER_START 0) the runs after its first two batches go to Dask, and
    the rows are the same either way."""
    started = []
    real = campaign._client

    class counted(real):
        def __enter__(self):
            started.append(1)
            return super().__enter__()
    monkeypatch.setattr(campaign, "_client", counted)
    varies = [campaign.parse_vary("q0=lin:-1.5:-0.5:40")]
    here = campaign.execute(tmp_path / "here", "example1-case1", varies, {"stop": 0.5},
                            engine="native", log=lambda s: None)
    assert started == []
    monkeypatch.setattr(campaign, "CLUSTER_START", 0.0)
    dask = campaign.execute(tmp_path / "dask", "example1-case1", varies, {"stop": 0.5},
                            engine="native", log=lambda s: None)
    assert started == [1]
    key = lambda r: r["run"]                                        # noqa: E731
    assert sorted(here, key=key) == sorted(dask, key=key) and len(here) == 40


@pytest.mark.slow  # a Dask LocalCluster
def test_a_failing_run_is_a_row_not_a_crash(tmp_path):
    varies = [campaign.parse_vary("q0=-1,1e4"), campaign.parse_vary("controller=li")]
    rows = campaign.execute(tmp_path, "example1-case1", varies, {"stop": 0.5}, workers=1)
    by_q0 = {float(r["q0"]): r for r in rows}
    assert by_q0[-1.0]["status"] == "ok"
    assert by_q0[1e4]["status"] == "failed" and "Diverged" in by_q0[1e4]["error"]
    bad = campaign.run_one("example1-case1", {}, {"lambda1": -1.0})
    assert bad["status"] == "failed" and "lambda1 = -1.0" in bad["error"]


@pytest.mark.parametrize("argv,message", [
    (["--vary", "q0=lin:1:2"], "expected lin:A:B:N"),
    (["--vary", "foo=1"], "unknown parameter 'foo'"),
    ([], "give at least one --vary"),
    (["--vary", "q0=1", "--workers", "0"], "--workers 0: must be >= 1"),
    (["--vary", "q0=1", "--set", "sigma=3"], "sigma = 3.0: must be in (0, 1)"),
])
def test_sweep_cli_errors(tmp_path, capsys, argv, message):
    # `fxsmc sweep` checks its extras before its arguments (test_extras.py: without them it
    # is one line, exit 1), so its input errors show only where they are installed.
    require_extras("distributed", "matplotlib")
    code = main(["sweep", "--scenario", "example1-case1", "--out", str(tmp_path / "o")] + argv)
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1


@pytest.mark.slow  # a Dask LocalCluster
def test_sweep_cli_writes_runs_summary_and_plot(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["sweep", "--scenario", "example1-case1", "--vary", "q0=-1,1",
                 "--stop", "0.5", "--workers", "1", "--out", str(out)]) == 0
    assert len(read(out / "runs.csv")) == 2
    assert "2 runs: 2 ok, 0 failed." in (out / "summary.md").read_text()
    assert (out / "metrics.png").read_bytes()[:4] == b"\x89PNG"
    assert math.isfinite(float(read(out / "runs.csv")[0]["IAE"]))


@pytest.mark.slow  # a Dask LocalCluster
def test_an_existing_scheduler_by_address(tmp_path):
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=campaign.DASHBOARD) as cluster:
        rows = campaign.execute(tmp_path, "example1-case1", [campaign.parse_vary("q0=-1,1")],
                                {"stop": 0.2}, scheduler=cluster.scheduler_address)
    assert [r["status"] for r in rows] == ["ok", "ok"]


def test_the_systems_summary_says_a_run_never_settled_whatever_runs_come_after(tmp_path):
    """instances.summary reads its rows in one pass: joint 1 never settled in the second of
    three runs (an empty cell), joint 2 settled in all; the largest settling time is None
    for joint 1 and the largest of the three for joint 2 (negative control: without the
    empty cell, joint 1's is the largest of its times)."""
    from fxsmc.campaigns import instances
    from fxsmc.fmi import systems
    spec = systems.BY_NAME["TwoLinkArm"]
    vary = campaign.parse_vary("arm.q1_0=-1,-2,-3", spec)

    def rows(never):
        for i, (t1, t2) in enumerate(((0.5, 0.7), (None if never else 0.9, 0.6), (0.4, 0.8))):
            yield {"arm.q1_0": str(-1.0 - i), "status": "ok", "error": "",
                   "settling_0.001_1": "" if t1 is None else repr(t1),
                   "settling_0.001_2": repr(t2), "reach_time_S_1": "0.1",
                   "reach_time_S_2": "0.1"}
    worst = instances.summary(str(tmp_path), rows(True), [vary], "t", "cmaster", spec)
    assert worst == {"joint1": None, "joint2": 0.8}
    text = (tmp_path / "summary.md").read_text()
    assert "| -2 | never |" in text and "joint1: some run never settled, joint2: 0.800 s" in text
    assert instances.summary(str(tmp_path), rows(False), [vary], "t", "cmaster", spec) == {
        "joint1": 0.9, "joint2": 0.8}
