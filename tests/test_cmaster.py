"""The C master (--engine cmaster, fmu_src/master/master.c): its traces equal the fmpy
master's bit for bit (np.array_equal on the raw doubles), in both orders, on every
parameter set of ClosedLoop.ssp, ClosedLoop-fmi3.ssp, TwoLinkArm.ssp and the suite's own
user loop made of native FMUs only (tests/userloop/native_plant.py: the user's
mass-spring-damper compiled from C, since the C master refuses the pythonfmu one); the
negative controls (another order, a parameter moved by one ulp) are not bit-equal; a
pythonfmu component is refused in one line naming it; an FMU's error is one line naming
the component, and the next run on the same process is sound."""
import os
import sys

import numpy as np
import pytest

from conftest import fmu_key, make_loop
from fxsmc import engines, models, scenarios
from fxsmc.cli import main
from fxsmc.engines import EngineError, cmaster
from fxsmc.engines.trace import Diverged, FmuError
from fxsmc.fmi import ssp
from fxsmc.results import traces

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "userloop"))
import native_plant  # noqa: E402

pytestmark = pytest.mark.slow

ORDERS = ("gauss-seidel", "jacobi")
SSPS = ("ClosedLoop.ssp", "ClosedLoop-fmi3.ssp", "TwoLinkArm.ssp")


@pytest.fixture(scope="module")
def native_user_loops(fmus, tmp_path_factory):
    """The suite's user loops (make_loop.py) with the plant compiled from C:
    {"MyLoop": .ssp, "TwoLoops": .ssp, "plant": MassSpringDamper-c.fmu}."""
    out = str(tmp_path_factory.mktemp("native-userloop"))
    plant = native_plant.build(out)
    paths = make_loop.build(out, fmus[fmu_key(models.BY_NAME["FixedTimeSMC"], "native")],
                            fmus[fmu_key(models.BY_NAME["Reference"], "native")], plant)
    return dict(paths, plant=plant)


def same(a, b):
    """Bit for bit: the same columns in the same order, every double equal."""
    return list(a) == list(b) and all(np.array_equal(a[c], b[c]) for c in a)


def runs_of(path, order):
    system = ssp.load(path)
    for name in ssp.set_names(system):
        values = ssp.run_values(system, name)
        yield name, (engines.run(values, "fmpy", ssp=str(path), order=order),
                     engines.run(values, "cmaster", ssp=str(path), order=order))


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("file", SSPS)
def test_every_set_is_the_fmpy_masters_trace_bit_for_bit(fmus, file, order):
    sets = 0
    for name, (fmpy, cmaster) in runs_of(fmus[file], order):
        assert same(fmpy, cmaster), (file, name, order)
        assert len(cmaster["time"]) == 10001
        sets += 1
    assert sets >= 6


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("loop", ("MyLoop", "TwoLoops"))
def test_the_users_native_loop_is_the_fmpy_masters_trace_bit_for_bit(native_user_loops,
                                                                      loop, order):
    names = []
    for name, (fmpy, cmaster) in runs_of(native_user_loops[loop], order):
        assert same(fmpy, cmaster), (loop, name, order)
        assert "msd.x" in cmaster or "msd_a.x" in cmaster
        names.append(name)
    assert names == (["mine", "stiff"] if loop == "MyLoop" else ["mine"])


def test_another_order_or_a_parameter_one_ulp_off_is_not_bit_equal(fmus, native_user_loops):
    """Negative controls: the comparison sees a change of order and of one ulp."""
    path = fmus["TwoLinkArm.ssp"]
    system = ssp.load(path)
    values = ssp.run_values(system, "nominal")
    gs = engines.run(values, "cmaster", ssp=path)
    assert not same(gs, engines.run(values, "fmpy", ssp=path, order="jacobi"))
    off = dict(values, **{"controller1.lambda1": np.nextafter(values["controller1.lambda1"],
                                                              np.inf)})
    assert not same(gs, engines.run(off, "cmaster", ssp=path))
    assert same(gs, engines.run(values, "fmpy", ssp=path))
    loop = native_user_loops["MyLoop"]
    values = ssp.run_values(ssp.load(loop))
    off = dict(values, **{"msd.k": np.nextafter(values["msd.k"], 0.0)})
    assert not same(engines.run(values, "cmaster", ssp=loop),
                    engines.run(off, "fmpy", ssp=loop))


def test_runs_after_a_reset_are_the_first_runs(fmus):
    """The FMUs are instantiated once per process and reset between runs: a set run
    again after others gives its first trace."""
    path = fmus["ClosedLoop-fmi3.ssp"]
    system = ssp.load(path)
    first = engines.run(ssp.run_values(system, "example1-noisy"), "cmaster", ssp=path)
    for name in ("example2-li", "example1-case3"):
        engines.run(ssp.run_values(system, name), "cmaster", ssp=path, order="jacobi")
        engines.run(ssp.run_values(system, name), "cmaster", ssp=path)
    again = engines.run(ssp.run_values(system, "example1-noisy"), "cmaster", ssp=path)
    assert same(first, again)


def test_a_pythonfmu_component_is_refused_in_one_line_naming_it(user_loops, tmp_path,
                                                                capsys):
    path = user_loops["MyLoop"]
    values = ssp.run_values(ssp.load(path))
    with pytest.raises(EngineError) as err:
        engines.run(values, "cmaster", ssp=path)
    text = str(err.value)
    assert "\n" not in text and "'msd'" in text and "pythonfmu" in text
    assert main(["simulate", "--ssp", str(path), "--engine", "cmaster",
                 "--out", str(tmp_path / "d")]) == 2
    assert "'msd'" in capsys.readouterr().err
    # a campaign says so before its runs (each would fail alike), and writes nothing
    for command in (["sweep", "--vary", "msd.k=lin:1:2:2"], ["tune", "--budget", "2"]):
        assert main([*command, "--ssp", str(path), "--engine", "cmaster",
                     "--out", str(tmp_path / command[0])]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "'msd'" in err[0] and "pythonfmu" in err[0]
        assert not (tmp_path / command[0]).exists()


def test_simulate_writes_the_fmpy_engines_trace(fmus, tmp_path):
    path = fmus["TwoLinkArm.ssp"]
    for engine in ("cmaster", "fmpy"):
        assert main(["simulate", "--ssp", str(path), "--engine", engine, "--order", "jacobi",
                     "--out", str(tmp_path / engine)]) == 0
    a, b = (traces.read_csv(str(tmp_path / e / "trace.csv")) for e in ("cmaster", "fmpy"))
    assert same(a, b)


def test_an_fmus_error_is_one_line_naming_it_and_the_next_run_is_sound(native_user_loops):
    loop = native_user_loops["MyLoop"]
    values = ssp.run_values(ssp.load(loop))
    good = engines.run(values, "cmaster", ssp=loop)
    with pytest.raises(FmuError) as err:
        engines.run(dict(values, **{"msd.fault": 4}), "cmaster", ssp=loop)
    assert str(err.value) == ("msd: doStep returned error: doStep: the fault parameter "
                              "asked for an error")
    assert same(good, engines.run(values, "cmaster", ssp=loop))


def test_a_divergence_is_the_fmpy_masters_error(native_user_loops):
    loop = native_user_loops["MyLoop"]
    values = dict(ssp.run_values(ssp.load(loop)), **{"msd.d_amplitude": 1e18})
    errors = []
    for engine in ("fmpy", "cmaster"):
        with pytest.raises(Diverged) as err:
            engines.run(values, engine, ssp=loop)
        errors.append(str(err.value))
    assert errors[0] == errors[1] == ("the closed loop diverged at t = 0.004 s "
                                      "(|msd.v| = 1.02e+12)")


def _equal(a, b):
    """Metrics equal bit for bit (== on the floats; None for None), nested."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return a == b and type(a) is type(b)


@pytest.mark.parametrize("file", SSPS)
def test_metrics_computed_in_c_are_numpys_bit_for_bit(fmus, native_user_loops, file):
    from fxsmc.results import metrics, output
    for path in (fmus[file], native_user_loops["TwoLoops"]):
        system = ssp.load(path)
        for name in ssp.set_names(system):
            values = ssp.run_values(system, name)
            trace = engines.run(values, "cmaster", ssp=path)
            numpy = output.system_metrics(trace, values)
            if not system.spec.per_component:
                numpy = dict(numpy, d_error_rms=metrics.d_error_rms(trace, values["m"]))
            c = engines.get("cmaster").run_metrics(values, ssp=path)
            assert _equal(numpy, c), (path, name)
    # negative control: a metric one ulp off is seen
    off = dict(c)
    key = next(iter(off))
    off[key] = dict(off[key], IAE=np.nextafter(off[key]["IAE"], 1.0))
    assert not _equal(numpy, off)


def test_the_native_engines_metrics_in_c_are_numpys_bit_for_bit():
    from fxsmc.fmi import master_library
    from fxsmc.results import metrics
    master_library.ensure()
    assert cmaster.library_if_built() is not None       # the metrics below are C's
    native = engines.get("native")
    for name in scenarios.SCENARIOS:
        values = scenarios.values(name)
        trace = engines.run(values, "native")
        numpy = dict(metrics.compute(trace, values["sigma"]),
                     d_error_rms=metrics.d_error_rms(trace, values["m"]))
        c = native.run_metrics(values)
        assert _equal(numpy, c), name
        assert _equal(native.run_metrics_batch([values])[0], c), name
    # negative controls: another gain gives other metrics; a refused value fails its run only
    assert not _equal(native.run_metrics(dict(values, lambda1=3.3)), c)
    got = native.run_metrics_batch([dict(values, sigma=-1.0), values])
    assert isinstance(got[0], Exception) and _equal(got[1], c)


def test_the_c_sum_is_numpys_pairwise_sum():
    import ctypes
    from fxsmc.engines import cmaster
    lib, rng = cmaster.library(), np.random.default_rng(7)
    for n in [*range(0, 140), 255, 256, 257, 8191, 8192, 8193, 10000, 10001, 100001]:
        x = rng.standard_normal(n) * 10.0 ** rng.uniform(-6, 6, n)
        assert lib.fxm_sum(x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), n) == \
            float(np.sum(x)), n
    x = rng.standard_normal(10000) * 10.0 ** rng.uniform(-6, 6, 10000)
    naive = 0.0
    for v in x.tolist():                # left to right: another order, another double
        naive += v
    assert float(np.sum(x)) != naive


def test_a_campaign_row_on_cmaster_is_the_fmpy_engines_row(fmus, native_user_loops):
    from fxsmc.campaigns import campaign
    for path, changes in ((fmus["TwoLinkArm.ssp"], {"arm.q1_0": -0.8}),
                          (native_user_loops["MyLoop"], {"msd.k": 12.0})):
        spec = ssp.load(path).spec
        scenario = f"{spec.ident}:{spec.default_set}"
        rows = [campaign.run_one(scenario, {}, changes, e, ssp=str(path))
                for e in ("cmaster", "fmpy")]
        assert rows[0]["status"] == "ok" and rows[0] == rows[1]
    path = fmus["ClosedLoop.ssp"]
    rows = [campaign.run_one("example1-case1", {}, {"q0": -0.5}, e, ssp=str(path))
            for e in ("cmaster", "fmpy")]
    assert rows[0]["status"] == "ok" and rows[0] == rows[1] and rows[0]["d_error_rms"] > 0


def _rows(path):
    import csv
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_sweep_of_a_native_loop_runs_on_cmaster_with_the_fmpy_engines_rows(native_user_loops,
                                                                           tmp_path, capsys):
    from fxsmc.campaigns import campaign
    path = native_user_loops["MyLoop"]
    assert main(["sweep", "--ssp", str(path), "--vary", "msd.k=4,8,20", "--stop", "2",
                 "--workers", "2", "--out", str(tmp_path / "sweep")]) == 0
    assert "3 runs (3 ok, 0 failed, cmaster engine," in capsys.readouterr().out
    rows = _rows(tmp_path / "sweep" / "runs.csv")
    spec = ssp.load(path).spec
    for row in rows:
        fmpy = campaign.run_one(f"{spec.ident}:mine", {"stop": 2.0},
                                {"msd.k": float(row["msd.k"])}, "fmpy", ssp=str(path))
        assert {k: float(v) for k, v in row.items() if k in fmpy and v not in ("ok", "")} == \
            {k: v for k, v in fmpy.items() if isinstance(v, float)}


def test_a_tune_on_cmaster_is_the_tune_on_fmpy_evaluation_for_evaluation(native_user_loops,
                                                                         tmp_path):
    """Bit-equal metrics make the optimizer ask the same points: the same runs.csv."""
    path = native_user_loops["TwoLoops"]
    for engine in ("cmaster", "fmpy"):
        assert main(["tune", "--ssp", str(path), "--budget", "8", "--set", "stop=1",
                     "--engine", engine, "--workers", "1",
                     "--out", str(tmp_path / engine)]) == 0
    a, b = (_rows(tmp_path / e / "runs.csv") for e in ("cmaster", "fmpy"))
    assert len(a) == 8 and a == b and all(r["status"] == "ok" for r in a)


def test_a_segfault_in_one_run_of_50_is_one_failed_row_naming_it(native_user_loops, tmp_path):
    """A Dask campaign on cmaster: the run whose plant segfaults (msd.c's fault = 1) is a
    failed row naming the signal and the FMU call; the 49 others are the rows they are
    alone."""
    from fxsmc.campaigns import campaign
    path = native_user_loops["MyLoop"]
    scenario = f"{ssp.load(path).spec.ident}:mine"
    plan = [{"msd.k": 4.0 + 0.1 * i, "msd.fault": int(i == 17)} for i in range(50)]
    rows = campaign.execute(tmp_path / "faults", scenario, [], {"stop": 1.0},
                            engine="cmaster", workers=2, plan=plan, ssp=str(path))
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(rows) == 50 and len(failed) == 1
    assert failed[0]["msd.fault"] == "1" and failed[0]["error"] == (
        "RunFault: the run's process was killed by signal 11 (Segmentation fault) in msd's "
        "doStep")
    ok = {r["run"]: r for r in rows if r["status"] == "ok"}
    for i in (0, 16, 18, 49):
        alone = campaign.run_one(scenario, {"stop": 1.0}, plan[i], "cmaster", ssp=str(path))
        assert float(ok[campaign.run_key(i, plan[i])]["IAE"]) == alone["IAE"]


@pytest.mark.parametrize("processes", (1, 2, 3))
def test_a_hang_is_cut_at_the_runs_limit_and_an_abort_is_its_runs_failure(native_user_loops,
                                                                          processes):
    """In one child process or several at once (each taking the next run), each fault is
    its own run's, and the others are their runs alone."""
    from fxsmc.campaigns import campaign
    path = native_user_loops["MyLoop"]
    scenario = f"{ssp.load(path).spec.ident}:mine"
    faults = {3: 2, 5: 3, 7: 4}             # hang, abort, an fmi2Error
    batch = [(str(i), {"msd.k": 5.0 + i, "msd.fault": faults.get(i, 0)}) for i in range(10)]
    rows = {k: row for k, _, row in campaign.run_batch(scenario, {"stop": 1.0}, batch,
                                                       "cmaster", ssp=str(path), limit=1.0,
                                                       processes=processes)}
    assert rows["3"]["error"] == ("RunFault: the run outlived its limit of 1 s in msd's doStep "
                                  "and was stopped")
    assert rows["5"]["error"] == ("RunFault: the run's process was killed by signal 6 "
                                  "(Aborted) in msd's doStep")
    assert rows["7"]["error"] == ("FmuError: msd: doStep returned error: doStep: the fault "
                                  "parameter asked for an error")
    assert [k for k, r in rows.items() if r["status"] == "ok"] == ["0", "1", "2", "4", "6",
                                                                   "8", "9"]
    for k in ("0", "4", "9"):               # the runs after a fault are the runs alone
        assert rows[k] == campaign.run_one(scenario, {"stop": 1.0}, dict(batch[int(k)][1]),
                                           "cmaster", ssp=str(path))


def test_a_campaign_on_cmaster_runs_in_its_own_process_on_every_core(native_user_loops,
                                                                    tmp_path, monkeypatch):
    """No --workers, no --scheduler: no Dask cluster is started (the C master's batches use
    every core by themselves), the segfault is still its run's failed row, and the rows are
    the Dask campaign's; negative control: with --workers, a cluster is started."""
    from fxsmc.campaigns import campaign
    path = native_user_loops["MyLoop"]
    scenario = f"{ssp.load(path).spec.ident}:mine"
    plan = [{"msd.k": 4.0 + 0.1 * i, "msd.fault": int(i == 5)} for i in range(30)]
    on_dask = campaign._client

    def no_cluster(*a):
        raise AssertionError("a Dask cluster was started")
    monkeypatch.setattr(campaign, "_client", no_cluster)
    monkeypatch.setattr(campaign, "CLUSTER_START", 0.0)     # whatever it would save
    local = campaign.execute(tmp_path / "local", scenario, [], {"stop": 1.0},
                             engine="cmaster", plan=plan, ssp=str(path))
    assert len(local) == 30 and [r["msd.fault"] for r in local
                                 if r["status"] != "ok"] == ["1"]
    with pytest.raises(AssertionError, match="cluster was started"):
        campaign.execute(tmp_path / "asked", scenario, [], {"stop": 1.0}, engine="cmaster",
                         plan=plan, ssp=str(path), workers=1)
    monkeypatch.setattr(campaign, "_client", on_dask)
    dask = campaign.execute(tmp_path / "dask", scenario, [], {"stop": 1.0}, engine="cmaster",
                            plan=plan, ssp=str(path), workers=1)
    key = lambda r: r["run"]                                        # noqa: E731
    assert sorted(local, key=key) == sorted(dask, key=key)


def test_a_task_of_one_run_keeps_its_segfault_too(native_user_loops):
    from fxsmc.campaigns import campaign
    path = native_user_loops["MyLoop"]
    scenario = f"{ssp.load(path).spec.ident}:mine"
    (_, _, row), = campaign.run_batch(scenario, {"stop": 1.0}, [("0", {"msd.fault": 1})],
                                      "cmaster", ssp=str(path))
    assert row["status"] == "failed" and "signal 11" in row["error"]


def _forks():
    """The pids of this process's children that are copies of it (fork, no exec: its command
    line), e.g. the C master's batch processes; not a Dask cluster's spawned workers."""
    def read(path):
        with open(path, "rb") as fh:
            return fh.read()
    mine, out = read("/proc/self/cmdline"), set()
    for entry in os.listdir("/proc"):
        try:
            ppid = int(read(f"/proc/{entry}/stat").rpartition(b")")[2].split()[1])
            if ppid == os.getpid() and read(f"/proc/{entry}/cmdline") == mine:
                out.add(int(entry))
        except (OSError, ValueError):
            continue                    # not a process, or it ended meanwhile
    return out


def _own_loop(native_user_loops, tmp_path):
    """A copy of MyLoop under another path: a C master (and children) of its own."""
    import shutil
    path = str(tmp_path / "Mine.ssp")
    shutil.copyfile(native_user_loops["MyLoop"], path)
    return path, f"{ssp.load(path).spec.ident}:mine"


on_linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


@on_linux
def test_the_batch_processes_outlive_their_batch_and_a_dead_one_is_replaced(
        native_user_loops, tmp_path):
    """A batch costs no fork: the children of the first batch run the next one (the same
    pids, the same rows); a child that dies in a run (a segfault) is replaced by a fresh
    one for the runs after it."""
    from fxsmc.campaigns import campaign
    path, scenario = _own_loop(native_user_loops, tmp_path)
    batch = [(str(i), {"msd.k": 5.0 + i}) for i in range(6)]
    before = _forks()
    first = campaign.run_batch(scenario, {"stop": 0.2}, batch, "cmaster", ssp=path,
                               processes=2)
    kids = _forks() - before
    assert len(kids) == 2 and all(row["status"] == "ok" for _, _, row in first)
    assert campaign.run_batch(scenario, {"stop": 0.2}, batch, "cmaster", ssp=path,
                              processes=2) == first
    assert _forks() - before == kids
    # the crash early in a longer batch: its child's place has runs left for a new one
    crash = [(str(i), {"msd.k": 5.0 + i, "msd.fault": int(i == 1)}) for i in range(16)]
    rows = {k: row for k, _, row in campaign.run_batch(scenario, {"stop": 1.0}, crash,
                                                       "cmaster", ssp=path, processes=2)}
    assert "signal 11" in rows["1"]["error"] and all(
        rows[k]["status"] == "ok" for k in rows if k != "1")
    now = _forks() - before
    assert len(now) == 2 and len(now & kids) == 1


@on_linux
def test_a_fork_of_the_process_makes_children_of_its_own(native_user_loops, tmp_path):
    """A process forked from one whose master has batch processes (multiprocessing's fork)
    does not hand runs to them: its batch makes its own and gives the same rows, and the
    parent's children go on as they were."""
    import json
    from fxsmc.campaigns import campaign
    path, scenario = _own_loop(native_user_loops, tmp_path)
    batch = [(str(i), {"msd.k": 5.0 + i}) for i in range(4)]
    first = campaign.run_batch(scenario, {"stop": 0.2}, batch, "cmaster", ssp=path,
                               processes=2)
    kids = _forks()
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:                                        # the forked copy
        try:
            rows = campaign.run_batch(scenario, {"stop": 0.2}, batch, "cmaster", ssp=path,
                                      processes=2)
            os.write(write, json.dumps([rows, len(_forks())]).encode())
        finally:
            os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as fh:
        rows, own = json.loads(fh.read())
    os.waitpid(pid, 0)
    assert rows == json.loads(json.dumps(first)) and own == 2     # two children of its own
    assert campaign.run_batch(scenario, {"stop": 0.2}, batch, "cmaster", ssp=path,
                              processes=2) == first and kids <= _forks()


def test_a_batch_larger_than_the_shared_memory_gets_more(native_user_loops, tmp_path):
    """2100 runs need more than the first batch's shared memory (1 MiB; 512 bytes of
    message a run): the batch processes are made again with more, and every row is the
    row of the same run in this process."""
    from fxsmc.campaigns import campaign
    path, scenario = _own_loop(native_user_loops, tmp_path)
    small = [(str(i), {"msd.k": 5.0 + i}) for i in range(4)]
    campaign.run_batch(scenario, {"stop": 0.01}, small, "cmaster", ssp=path, processes=2)
    batch = [(str(i), {"msd.k": 1.0 + 0.01 * i}) for i in range(2100)]
    rows = campaign.run_batch(scenario, {"stop": 0.01}, batch, "cmaster", ssp=path,
                              processes=2)
    here = campaign.run_batch(scenario, {"stop": 0.01}, batch, "cmaster", ssp=path,
                              processes=0)
    assert rows == here and len({row["IAE"] for _, _, row in rows}) == 2100


def test_bench_tune_times_one_tune_on_both_masters_with_the_same_evaluations(
        native_user_loops, user_loops, capsys):
    """bench --tune: the seconds of each and the target's verdict, for a tune whose
    evaluations are the same on both; one line and exit 2 without --ssp, for N < 1 and
    for a loop the C master cannot run (a pythonfmu plant)."""
    path = native_user_loops["MyLoop"]
    assert main(["bench", "--ssp", path, "--tune", "8"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("tune of 8 evaluations: MyLoop (") and "set mine" in out[0]
    assert len(out) == 5
    assert [line.split()[0] for line in out[1:3]] == ["cmaster", "fmpy"]
    assert out[3] == "the same evaluations on both (runs.csv): yes"
    assert out[4].startswith("a tune on fmpy over the same tune on the C master: ")
    for args, why in ((["--tune", "8"], "--tune goes with --ssp"),
                      (["--ssp", path, "--tune", "0"], "--tune 0: must be >= 1"),
                      (["--ssp", user_loops["MyLoop"], "--tune", "8"], "pythonfmu")):
        assert main(["bench", *args]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and why in err[0]


def test_the_apps_loop_of_a_native_ssp_runs_on_cmaster(native_user_loops, user_loops,
                                                      monkeypatch):
    from fxsmc.app import controls
    from fxsmc.app.ssp_loop import SspLoop
    monkeypatch.setattr(controls, "SPANS", dict(controls.SPANS))   # the page's, one a process
    mine = SspLoop(native_user_loops["MyLoop"])
    assert mine.engine() == "cmaster"
    values = ssp.run_values(mine.system)
    run = mine.run(values)
    assert run.engine == "cmaster"
    assert same(run.trace, engines.run(values, "fmpy", ssp=mine.path))
    # its pythonfmu plant needs Python in the host: fmpy runs it (negative control)
    assert SspLoop(user_loops["MyLoop"]).engine() == "fmpy"


def test_without_the_c_masters_library_a_native_campaign_row_is_the_same(monkeypatch):
    """A worker whose copy of fxsmc has no built C master: its native runs' metrics come
    from their traces, the same bits."""
    from fxsmc.campaigns import campaign
    with_c = campaign.run_one("example1-case1", {}, {"q0": -0.5}, "native")
    monkeypatch.setattr(cmaster, "library_if_built", lambda: None)
    assert engines.get("native").run_metrics(
        scenarios.values("example1-case1")) is None
    assert campaign.run_one("example1-case1", {}, {"q0": -0.5}, "native") == with_c
    batch = campaign.run_batch("example1-case1", {}, [("a", {"q0": -0.5})], "native")
    assert batch[0][2] == with_c and with_c["status"] == "ok"
