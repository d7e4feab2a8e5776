"""Reference: the reference trajectory q_r(t) and its derivatives as an FMI 2.0
co-simulation unit. Declares its variables and delegates to fxsmc.plant."""
from pythonfmu import Fmi2Causality
from pythonfmu.enums import Fmi2Initial

from fxsmc.fmi import Face as Fmi2Slave      # the name pythonfmu's loader looks for
from fxsmc.interface import REFERENCE_OUTPUTS, REFERENCE_ROWS
from fxsmc.plant import reference

ROWS, OUTPUTS = REFERENCE_ROWS, REFERENCE_OUTPUTS


class Reference(Fmi2Slave):
    model_description = "Reference trajectory q_r = offset + A sin(w t + phase), or constant"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.declare_parameters(ROWS)
        # The outputs are calculated from the parameters when initialization ends.
        self.declare_reals(Fmi2Causality.output, OUTPUTS, Fmi2Initial.calculated)
        self.model = None

    def exit_initialization_mode(self):
        self.model = reference(self.table_values(ROWS))
        self.publish(self.start_time)

    def publish(self, t):
        self.q_ref, self.qd_ref, self.qdd_ref = self.model(t)

    def do_step(self, current_time, step_size):
        self.publish(current_time + step_size)
        return True
