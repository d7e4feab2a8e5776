"""ComputedTorque: the computed-torque law of the two-link arm as an FMI 2.0 co-simulation
unit: its variables come from its descriptor, its work from fxsmc.arm.torque.

v1_applied and v2_applied depend directly on tau1_applied and tau2_applied (declared in
ModelStructure): setting either recomputes them from the last step's v, q2 and tau, so that
a master which sets the arm's tau_applied after the arm's step hands each controller what
the arm applied over that step before the controller's next step. With
v_applied_feedthrough = false (libcosim, which reads outputs only after doStep) doStep sets
them instead, with tau_applied = the tau of our previous step (what a Jacobi arm integrates
over the coming one) plus the actuator limit's difference the arm reported for the tau
before it: the same numbers as re-reading them after the arm's step, while nothing
saturates."""
import math

from fxsmc.arm.torque import computed_torque
from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import COMPUTED_TORQUE

INPUTS = [s.name for s in COMPUTED_TORQUE.inputs]


class ComputedTorque(Fmi2Slave):
    descriptor = COMPUTED_TORQUE
    law = None                  # made when initialization ends

    def exit_initialization_mode(self):
        self.law = computed_torque(self.table_values(COMPUTED_TORQUE.rows))
        self.last = (0.0, 0.0, 0.0, 0.0, 0.0)   # v1, v2, q2, tau1, tau2 of the last step
        # lagged mode: our tau of the last step and of the one before (start: our start tau)
        self.tau_last = self.tau_before = (self.tau1, self.tau2)

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        if self.law is not None and self.v_applied_feedthrough:
            self.publish_applied()

    def publish_applied(self):
        self.v1_applied, self.v2_applied = self.law.v_applied(
            *self.last, self.tau1_applied, self.tau2_applied)

    def do_step(self, current_time, step_size):
        self.check_inputs(INPUTS, current_time)
        self.check_step(step_size)
        self.tau1, self.tau2 = self.law.tau(self.v1, self.v2, self.q1, self.q2, self.qd1,
                                            self.qd2)
        self.last = (self.v1, self.v2, self.q2, self.tau1, self.tau2)
        if self.v_applied_feedthrough:
            self.publish_applied()
        else:
            # A Jacobi arm integrates our last tau over the coming step: that is what the
            # controllers' next step must see as applied; the arm's limit enters by the
            # difference it reported for the tau before (tau_applied now answers that one).
            applied = [t + (a - b) for t, a, b in zip(
                self.tau_last, (self.tau1_applied, self.tau2_applied), self.tau_before)]
            self.v1_applied, self.v2_applied = self.law.v_applied(*self.last, *applied)
            self.tau_before, self.tau_last = self.tau_last, (self.tau1, self.tau2)
        outputs = (self.tau1, self.tau2, self.v1_applied, self.v2_applied)
        if not all(math.isfinite(x) for x in outputs):
            self.fail(f"an output overflowed at t = {current_time:g}: {outputs}")
        return True
