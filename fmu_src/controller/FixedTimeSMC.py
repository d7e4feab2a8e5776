"""FixedTimeSMC: the fixed-time sliding-mode controller with its disturbance observer as an
FMI 2.0 co-simulation unit: its variables come from its descriptor, its work from
fxsmc.paper.sampled."""
from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import CONTROLLER
from fxsmc.paper.sampled import SampledController

ROWS = CONTROLLER.rows
INPUTS = [s.name for s in CONTROLLER.inputs]


class FixedTimeSMC(Fmi2Slave):
    descriptor = CONTROLLER

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.ctrl = None
        self.retune_pending = False
        self.u_applied_connected = False

    # u_applied counts as connected once the host sets it while stepping: masters set
    # connected inputs then, and leave unconnected ones alone.
    @property
    def u_applied(self):
        return self._u_applied

    @u_applied.setter
    def u_applied(self, value):
        self._u_applied = value
        if getattr(self, "ctrl", None) is not None:
            self.u_applied_connected = True

    def exit_initialization_mode(self):
        values = self.table_values(ROWS)
        try:
            self.ctrl = SampledController(values)
        except ValueError as exc:          # a combination the table cannot check alone
            self.fail(f"invalid parameter: {exc}")

    def do_step(self, current_time, step_size):
        if self.retune_pending:
            self.ctrl.retune(self.table_values(ROWS))
            self.retune_pending = False
        self.check_inputs(INPUTS, current_time)
        try:
            s = self.ctrl.step(current_time, self.q, self.qd, self.q_ref, self.qd_ref,
                               self.qdd_ref, self.f,
                               self.u_applied if self.u_applied_connected else None)
        except (ValueError, ArithmeticError) as exc:
            self.fail(str(exc))
        self.u, self.S, self.e1, self.e2, self.d_hat = s.u, s.S, s.e1, s.e2, s.d_hat
        return True
