"""`fxsmc tune` started from the page: fxsmc.campaigns.tune.search in a background thread
(its evaluations on a Dask LocalCluster of worker processes), one job per click.

The job's runs.csv goes to a temporary folder that is removed when the tune ends: the page
writes no file the user keeps. Its progress is that file's rows, which the tune writes one
per evaluation as they arrive. The server keeps nothing of a session but its jobs, each
under an unguessable id that only the session's own store holds; a finished job is dropped
after KEEP seconds.
"""
import csv
import os
import secrets
import shutil
import tempfile
import threading
import time

from fxsmc import extras
from fxsmc.fmi.ssp import DEFAULT_SET

KEEP = 3600.0
_JOBS = {}
_LOCK = threading.Lock()


class Job:
    def __init__(self, values, objective, max_peak_u, max_tv, guaranteed, varies, budget,
                 seed, engine, workers=None, scenario=None, ssp=None):
        from fxsmc.campaigns import tune
        extras.require_all(("distributed", "cma"), "a tune")
        if scenario is None:
            # Every value of the page is the base (as `fxsmc tune --ssp` takes its set's):
            # the scenario name only satisfies the signature.
            self.problem = tune.make_problem(DEFAULT_SET, varies, {}, objective, max_peak_u,
                                             max_tv, guaranteed, budget, seed, values)
        else:       # an SSP's system: its set, every value of the page fixed on top of it
            fixed = {k: v for k, v in values.items() if k != "system"}
            self.problem = tune.make_problem(scenario, varies, fixed, objective, max_peak_u,
                                             max_tv, guaranteed, budget, seed)
        self.engine, self.workers, self.ssp = engine, workers, ssp
        self.out = tempfile.mkdtemp(prefix="fxsmc-app-tune-")
        self.done, self.error, self.best, self.log = False, "", None, "starting"
        self.finished_at = None
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        from fxsmc.campaigns import tune
        try:
            rows = tune.search(self.problem, self.out, self.engine, ssp=self.ssp,
                               workers=self.workers, label="app tune", log=self._log)
            found = tune.best(self.problem, rows)
            if found is None:
                self.error = f"no setting of {len(rows)} evaluations met the constraints"
            else:
                i, row = found
                varied = tune.varied_of(self.problem, row)
                self.best = {"index": i, "varied": varied, "row": dict(row),
                             "values": self.problem.values(varied)}
        except Exception as exc:                 # shown on the page as one line
            self.error = f"the tune failed: {type(exc).__name__}: {exc}".splitlines()[0]
        finally:
            shutil.rmtree(self.out, ignore_errors=True)
            self.finished_at = time.monotonic()
            self.done = True

    def _log(self, line):
        self.log = line

    def progress(self):
        """(evaluations done, budget, best objective so far or None)."""
        from fxsmc.campaigns import tune
        if self.done:
            n = self.problem.budget if self.best or not self.error else 0
            return n, self.problem.budget, (float(self.best["row"][tune.OBJECTIVES[
                self.problem.objective]]) if self.best else None)
        rows = _complete_rows(os.path.join(self.out, "runs.csv"))
        so_far = tune.best_so_far(self.problem, rows)
        best = so_far[-1] if so_far and so_far[-1] == so_far[-1] else None
        return len(rows), self.problem.budget, best


def _complete_rows(path):
    """The rows of a runs.csv being written: those whose line has ended."""
    try:
        with open(path, newline="") as fh:
            text = fh.read()
    except OSError:
        return []
    return list(csv.DictReader(text[:text.rfind("\n") + 1].splitlines()))


def start(*args, **kwargs):
    """A new running Job (Job's arguments) and its id."""
    job = Job(*args, **kwargs)
    key = secrets.token_hex(16)
    with _LOCK:
        now = time.monotonic()
        for k in [k for k, j in _JOBS.items() if j.done and now - j.finished_at > KEEP]:
            del _JOBS[k]
        _JOBS[key] = job
    job.thread.start()
    return key


def get(key):
    """The Job of an id, or None (unknown, or dropped)."""
    with _LOCK:
        return _JOBS.get(key) if key else None
