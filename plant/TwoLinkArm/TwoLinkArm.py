"""TwoLinkArm: the planar two-link arm M(q) q'' + C(q, q') q' + G(q) + B q' = tau + d as an
FMI 2.0 co-simulation unit: its variables come from its descriptor, its work from
fxsmc.arm.plant."""
from fxsmc.arm.plant import initial_state, measure, sensor, two_link_arm
from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import TWO_LINK_ARM


class TwoLinkArm(Fmi2Slave):
    descriptor = TWO_LINK_ARM   # its outputs are calculated when initialization ends
    model = None                # made when initialization ends

    def exit_initialization_mode(self):
        values = self.table_values(TWO_LINK_ARM.rows)
        self.model, self.sensor = two_link_arm(values), sensor(values)
        self.x = initial_state(values)                          # the state
        self.tau1_applied = self.tau2_applied = 0.0
        self.publish(self.start_time)

    def publish(self, t):
        self.q1, self.q2, self.qd1, self.qd2 = measure(self.sensor, self.x)
        self.d1, self.d2 = self.model.d(t)

    def do_step(self, current_time, step_size):
        self.check_inputs(["tau1", "tau2"], current_time)
        self.check_step(step_size, self.model.max_step, "arm_max_step")
        tau1, tau2 = self.model.applied(self.tau1, self.tau2)
        self.x = self.model.advance(self.x, current_time, step_size, tau1, tau2)
        if not all(abs(s) < 1e12 for s in self.x):
            self.fail(f"the arm diverged at t = {current_time + step_size:g} s")
        self.tau1_applied, self.tau2_applied = tau1, tau2
        self.publish(current_time + step_size)
        return True
