"""The record of one engine: what it can run, and one `run` with keyword arguments.

The CLI, campaigns, tune and bench ask an engine's record (fxsmc.engines.ENGINES) what it
can do instead of testing its name: the stepping orders it supports, the FMI versions of the
FMUs it runs (none for the engines that run the loop without FMUs), whether campaigns may
use it, how many runs go in one campaign task, and what it needs installed. A request it
cannot run is refused by `check` with one EngineError line, before anything runs.
"""
import importlib
from dataclasses import dataclass, field, replace
from typing import Callable, Optional

from fxsmc import extras
from fxsmc.engines.trace import MAX_STEPS
from fxsmc.models import FMI_VERSION, KINDS, PYTHON_KINDS

# stepping order -> how a sentence spells it
ORDERS = {"gauss-seidel": "Gauss-Seidel", "jacobi": "Jacobi"}
# run's keyword -> the CLI option that sets it
FMU_OPTIONS = {"controller_fmu": "--controller-fmu", "plant_fmu": "--plant-fmu"}


class EngineError(ValueError):
    """A request an engine cannot run (an unknown engine, an order it does not step in, FMUs
    it does not run): one line, which the CLI turns into exit code 2."""


@dataclass(frozen=True)
class Request:
    """What a run asks of an engine besides the values: the one argument every engine's
    `run` takes. FMU engines: `ssp` (None: the built one), `controller_fmu` and `plant_fmu`
    (fxsmc.models.KINDS or a path; None: the SSD's FMUs), `wire_u_applied`, `log` (a list
    for the engine's warnings); the native engine: `library`, its built library (None:
    build/out's, built if needed); an engine that runs a controller on a target (pil):
    `mcu`, `precision` of its law, `firmware` (an ELF; None: built for the run's values),
    `target_instance` (the FixedTimeSMC component on it; None: the only one); every engine:
    `max_steps`, the most steps it runs."""
    order: str = None
    ssp: Optional[str] = None
    controller_fmu: Optional[str] = None
    plant_fmu: Optional[str] = None
    progress: Optional[Callable] = None
    wire_u_applied: bool = True
    log: Optional[list] = field(default=None, compare=False)
    library: Optional[str] = None   # also the C master's (fxsmc.engines.cmaster)
    max_steps: int = MAX_STEPS      # a longer run is refused (fxsmc.engines.trace)
    mcu: Optional[str] = None
    precision: Optional[str] = None
    firmware: Optional[str] = None
    target_instance: Optional[str] = None

    def system(self):
        """The SSP's System (fxsmc.fmi.ssp) with the FMUs this request chose: read once per
        process while the file (a folder's SSD) is unchanged (its path, size and mtime),
        since reading it costs more than a run of native FMUs (~10 ms); engines do not
        change it."""
        import os
        from fxsmc.engines import built_ssp
        from fxsmc.fmi import ssp
        path = self.ssp if self.ssp is not None else built_ssp()
        try:
            # a folder: its SSD's size and time (a file edited in place leaves the folder's)
            st = os.stat(os.path.join(path, ssp.SSD_NAME) if os.path.isdir(path) else path)
            key = (os.path.realpath(path), st.st_size, st.st_mtime_ns, self.controller_fmu,
                   self.plant_fmu)
        except OSError:
            key = None                  # not there: ssp.load says so
        if key is None or key not in _SYSTEMS:
            system = ssp.use_fmus(ssp.load(path), self.controller_fmu, self.plant_fmu)
            if key is None:
                return system
            if len(_SYSTEMS) >= 16:
                _SYSTEMS.clear()
            _SYSTEMS[key] = system
        return _SYSTEMS[key]


_SYSTEMS = {}       # (SSP path, size, mtime, FMU choices) -> System, for Request.system


@dataclass(frozen=True)
class Engine:
    name: str                   # --engine NAME
    summary: str                # one line, for `fxsmc simulate --help`
    code: str                   # an FMU engine's module, whose run(values, system, request)
                                # runs it; "" for a library engine (its system's record
                                # names the loop it runs: `loops`)
    orders: tuple = ("gauss-seidel",)   # the stepping orders it supports, its default first
    fmi_versions: tuple = ()    # the FMI versions of the FMUs it runs; () runs none
    native_only: bool = False   # runs no FMU that needs Python in the host (pythonfmu)
    campaigns: bool = True      # campaigns and tunes may use it
    batch: int = 1              # runs per campaign task (a task costs a few ms)
    bench_runs: int = 0         # runs `fxsmc bench` times at least (quick runs: a median
                                # that load does not dominate)
    needs: str = ""             # the optional Python module it needs (fxsmc.extras.EXTRA)
    tool: str = ""              # the program it needs installed (the engine finds it)
    same_trace_as: str = ""     # an engine whose trace this one's equals bit for bit
    initial_exchange: bool = True   # False: every input is 0 at its first step, and its
                                # trace starts at t = h (fmpy's simulate_ssp)
    library: bool = False       # runs a system's library loop (its record's `loops`), not
                                # its FMUs: only the systems whose record has one
    takes_library: bool = False  # its loop takes a built library (Request.library)
    forces: tuple = ()          # (row, value, why): a row it runs at that value in every
                                # component, whatever the set says; a --set of another
                                # value is refused (check_given)
    prepare: Callable = None    # (log) -> run's keywords a campaign builds once for its runs
    prepare_library: Callable = None    # (log) -> {"library": path}: what `prepare` builds
                                # besides the SSP, for a campaign on an SSP of its own
    metrics: bool = False       # its module (a library engine: its system's loop) computes
                                # a run's metrics where it runs (run_metrics): campaigns get
                                # them with no trace handed to Python
    isolates: bool = False      # its batches keep a run's crash or hang in that run by
                                # themselves: a campaign may run them in its own process
                                # (campaign.Runner) instead of Dask's workers
    parallel: bool = False      # its batches run `processes` runs at once (on every core)
    target: bool = False        # runs the SSP's controller on a target, not its FMU: takes
                                # --mcu and no --controller-fmu (fxsmc.engines.pil)

    @property
    def default_order(self):
        return self.orders[0]

    @property
    def runs_fmus(self):
        return bool(self.fmi_versions)

    def check(self, order=None, controller_fmu=None, plant_fmu=None):
        """The order this engine steps in for this request (None: its default), or
        EngineError saying why it cannot run it."""
        order = order or self.default_order
        if order not in ORDERS:
            raise EngineError(f"unknown order {order!r} (one of: {', '.join(ORDERS)})")
        if order not in self.orders:
            raise EngineError(self._order_refused(order))
        if controller_fmu and self.target:
            raise EngineError(f"--controller-fmu: --engine {self.name} runs the controller "
                              "on the target (its FMU is the SIL side: fxsmc target compare)")
        for key, kind in (("controller_fmu", controller_fmu), ("plant_fmu", plant_fmu)):
            if kind:
                self._check_fmu(FMU_OPTIONS[key], kind)
        return order

    def _order_refused(self, order):
        if not self.runs_fmus:
            return (f"--order {order} needs an FMU engine "
                    f"(--engine {_either(_names(lambda e: order in e.orders))})")
        own = " or ".join(ORDERS[o] for o in self.orders)
        return f"{self.name} steps in {own} order only (--order {'|'.join(self.orders)})"

    def _check_fmu(self, option, kind):
        path = option == FMU_OPTIONS["controller_fmu"] and is_fmu_path(kind)
        if kind not in KINDS and not path:
            also = " or the path of an .fmu" if option == FMU_OPTIONS["controller_fmu"] else ""
            raise EngineError(f"{option} {kind!r}: unknown FMU kind (one of: "
                              f"{', '.join(KINDS)}{also})")
        if not self.runs_fmus:
            raise EngineError(f"{option} needs an FMU engine "
                              f"(--engine {_either(_names(lambda e: e.runs_fmus))})")
        if path:            # its interface first, as validate-fmu checks it
            from fxsmc.fmi import interface
            try:
                version = int(interface.check(kind).fmi_version.split(".")[0])
            except interface.InterfaceError as exc:
                raise EngineError(f"{option} {exc}") from None
        else:
            version = FMI_VERSION[kind]
        if self.native_only and kind in PYTHON_KINDS:
            kinds = "|".join(k for k in KINDS if k not in PYTHON_KINDS)
            others = _either(_names(lambda e: e.runs_fmus and not e.native_only))
            raise EngineError(f"{self.name} runs native FMUs only ({option} {kinds}): "
                              f"{option} {kind} is a pythonfmu FMU, which needs Python in "
                              f"the host (--engine {others})")
        if version not in self.fmi_versions:
            own = " and ".join(f"{v}.0" for v in self.fmi_versions)
            kinds = "|".join(k for k in KINDS if FMI_VERSION[k] in self.fmi_versions)
            others = _either(_names(lambda e: version in e.fmi_versions))
            raise EngineError(f"{self.name} runs FMI {own} FMUs only ({option} {kinds}): "
                              f"{option} {kind} needs an engine that runs FMI {version}.0 "
                              f"FMUs (--engine {others})")

    def check_system(self, values):
        """EngineError unless this engine runs the system of `values` (fxsmc.fmi.systems):
        an engine of library loops runs only the systems whose record has its loop."""
        from fxsmc.fmi import systems
        spec = systems.of_values(values)
        if self.library and self.name not in spec.loops:
            having = [s.name for s in systems.SPECS if self.name in s.loops]
            raise EngineError(f"--engine {self.name} runs the library loop of "
                              f"{_either(having)} only; {spec.name} runs on its FMUs: "
                              f"--engine {_either(_names(lambda e: e.runs_fmus))}")

    def check_fmus(self, system):
        """EngineError naming a component of the SSP `system` (fxsmc.fmi.ssp.System) this
        engine cannot run: a campaign checks it before its runs, each of which would fail
        alike (an engine of native FMUs only and a pythonfmu component)."""
        if self.native_only:
            importlib.import_module(self.code).check(system)

    def check_given(self, given):
        """EngineError when `given` ({name or COMPONENT.NAME: value}, as --set gives them)
        asks for another value of a row this engine runs at its own (`forces`)."""
        for name, value in given.items():
            for row, forced, why in self.forces:
                if name.rpartition(".")[2] == row and value != forced:
                    raise EngineError(f"--set {name}={_text(value)}: --engine {self.name} "
                                      f"runs {row} = {_text(forced)} ({why})")

    def forced(self, values):
        """`values` with the rows this engine runs at its own value (`forces`) set to it."""
        if not self.forces:
            return dict(values)
        own = {row: forced for row, forced, _ in self.forces}
        return {k: own.get(k.rpartition(".")[2], x) for k, x in values.items()}

    def check_campaign(self):
        if not self.campaigns:
            raise EngineError(f"campaigns and tunes run on --engine "
                              f"{_either(_names(lambda e: e.campaigns))}, not {self.name}")

    def require(self):
        """Import the optional module it needs, or MissingExtra naming the extra."""
        if self.needs:
            extras.require(self.needs, f"--engine {self.name}")

    def run(self, values: dict, **options) -> dict:
        """The trace of one run of the resolved parameter values ({column: array}):
        `options` are Request's fields. A library engine runs the module its system's
        record names for it; an FMU engine its own module over the SSP's FMUs, and its
        trace goes through the one divergence check (fxsmc.engines.trace.check_diverged)."""
        from fxsmc.engines.trace import check_diverged, check_size, grid_error
        from fxsmc.fmi import systems
        from fxsmc.parameters import ParameterError
        request = Request(**options)
        request = replace(request, order=self.check(request.order, request.controller_fmu,
                                                    request.plant_fmu))
        self.check_system(values)
        spec = systems.of_values(values)
        why = grid_error(values)            # before any work: a whole number of steps...
        if why:
            raise ParameterError(why)
        check_size(values, len(spec.columns), request.max_steps)   # ...that fits in memory
        self.require()
        values = self.forced(values)
        if self.library:
            loop = importlib.import_module(spec.loops[self.name])
            return loop.run(values, progress=request.progress,
                            **({"library_path": request.library} if self.takes_library
                               else {}))
        system = request.system()
        trace = importlib.import_module(self.code).run(values, system, request)
        return check_diverged(trace, system.spec)

    def run_metrics(self, values: dict, **options) -> dict:
        """The metrics of one run (fxsmc.results.output.system_metrics's; the single-link
        loop's with its d_error_rms) of an engine whose record says it computes them
        (`metrics`), checked as `run` checks a request; the errors of `run`."""
        request, code = self._metrics_request(values, options)
        if self.library:
            return code.metrics(self.forced(values), library_path=request.library)
        return code.metrics(self.forced(values), request.system(), request)

    def run_metrics_batch(self, values_list, limit=None, processes=1, **options):
        """The metrics of each run of `values_list` (as run_metrics), or the exception of a
        run that failed, in one call of its module's metrics_batch; `limit`: a run's time
        limit in s (None: the module's); `processes`: how many its module may run at once
        (in child processes, where it isolates its runs). The request is checked once, as
        run_metrics does."""
        request, code = self._metrics_request(values_list[0], options)
        forced = [self.forced(v) for v in values_list]
        if self.library:
            return code.metrics_batch(forced, library_path=request.library, limit=limit,
                                      processes=processes)
        return code.metrics_batch(forced, request.system(), request, limit, processes)

    def _metrics_request(self, values, options):
        """The checked Request and the module that computes the metrics: the system's loop
        of this library engine (its record's loops), else the engine's own."""
        from fxsmc.fmi import systems
        request = Request(**options)
        request = replace(request, order=self.check(request.order, request.controller_fmu,
                                                    request.plant_fmu))
        self.check_system(values)
        self.require()
        module = systems.of_values(values).loops[self.name] if self.library else self.code
        return request, importlib.import_module(module)


def _text(value):
    """A value as --set spells it: true/false for a Boolean."""
    return str(value).lower() if isinstance(value, bool) else repr(value)


def is_fmu_path(kind):
    """Whether --controller-fmu names a file (a path, or a name ending in .fmu), not one
    of the package's FMU kinds."""
    return kind not in KINDS and (kind.endswith(".fmu") or "/" in kind or "\\" in kind)


def _names(where):
    from fxsmc.engines import names        # the registry is made of these records
    return names(where)


def _either(names):
    """'a', 'a or b', 'a, b or c'."""
    return " or ".join(filter(None, (", ".join(names[:-1]), names[-1])))
