"""Manipulator: the paper's single-link manipulator m q'' + b q' + n sin q = u + d as an
FMI 2.0 co-simulation unit: its variables come from its descriptor, its work from fxsmc.paper.plant."""
from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import MANIPULATOR
from fxsmc.paper.plant import manipulator, sensor


class Manipulator(Fmi2Slave):
    descriptor = MANIPULATOR    # its outputs are calculated when initialization ends
    model = None                # made when initialization ends

    def exit_initialization_mode(self):
        values = self.table_values(MANIPULATOR.rows)
        self.model, self.sensor = manipulator(values), sensor(values)
        self.x, self.xd = values["q0"], values["qd0"]           # the state
        self.u_applied = 0.0
        self.publish(self.start_time)

    def publish(self, t):
        self.q, self.qd = self.sensor.measure(self.x, self.xd)
        self.d = self.model.d(t) + self.d_ext
        self.f_nominal = self.model.f_nominal(self.q, self.qd)

    def do_step(self, current_time, step_size):
        self.check_inputs(["u", "d_ext"], current_time)
        self.check_step(step_size, self.model.max_step, "max_step")
        u = self.model.applied(self.u)
        self.x, self.xd = self.model.advance(self.x, self.xd, current_time, step_size,
                                             u + self.d_ext)
        if not (abs(self.x) < 1e12 and abs(self.xd) < 1e12):
            self.fail(f"the manipulator diverged at t = {current_time + step_size:g} s")
        self.u_applied = u
        self.publish(current_time + step_size)
        return True
