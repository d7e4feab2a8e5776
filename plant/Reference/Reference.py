"""Reference: the reference trajectory q_r(t) and its derivatives as an FMI 2.0
co-simulation unit: its variables come from its descriptor, its work from fxsmc.paper.plant."""
from fxsmc.fmi.face import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.models import REFERENCE
from fxsmc.paper.plant import reference


class Reference(Fmi2Slave):
    descriptor = REFERENCE      # its outputs are calculated when initialization ends
    model = None                # made when initialization ends

    def exit_initialization_mode(self):
        self.model = reference(self.table_values(REFERENCE.rows))
        self.publish(self.start_time)

    def publish(self, t):
        self.q_ref, self.qd_ref, self.qdd_ref = self.model(t)

    def do_step(self, current_time, step_size):
        self.publish(current_time + step_size)
        return True
