/* model.c: the Reference FMUs' model; see model.h (plant/Reference/Reference.py). */
#include "model.h"

#include <math.h>
#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* Reference.publish: the outputs at time t. Valid parameters can still overflow them
   (ref_amplitude = ref_frequency = 1e200): a host never gets a non-finite output from a
   call that succeeded. 0 or -1. */
static int publish(FxModel *m, double t, char *msg, size_t size)
{
    static const unsigned outputs[] = {VR_q_ref, VR_qd_ref, VR_qdd_ref};
    char a[32], b[32];
    unsigned i;
    fx_reference_eval(&m->reference, t, &m->v[VR_q_ref], &m->v[VR_qd_ref], &m->v[VR_qdd_ref]);
    for (i = 0; i < sizeof outputs / sizeof outputs[0]; i++) {
        if (!isfinite(m->v[outputs[i]])) {
            fx_format_number(a, sizeof a, m->v[outputs[i]]);
            fx_format_number(b, sizeof b, t);
            fx_append(msg, size, "%s = %s at t = %s: the reference overflowed",
                      fx_variables[outputs[i]].name, a, b);
            return -1;
        }
    }
    return 0;
}

/* Reference.exit_initialization_mode: table_values, reference(values), the outputs at the
   start time t. */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size)
{
    const double *v = m->v;
    if (fx_check_parameters(fx_variables, FX_N_VARIABLES, v, msg, size))
        return -1;
    m->reference.kind = (int)v[VR_reference];
    m->reference.amplitude = v[VR_ref_amplitude];
    m->reference.frequency = v[VR_ref_frequency];
    m->reference.phase = v[VR_ref_phase];
    m->reference.offset = v[VR_ref_offset];
    m->initialized = 1;
    return publish(m, t, msg, size);
}

/* Reference.do_step: the outputs at t + h. */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    return publish(m, t + h, msg, size);
}

int fx_model_valid(const FxModel *m)
{
    return !m->initialized || fx_reference_valid(&m->reference) == 0;
}
