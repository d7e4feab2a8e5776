/* model.c: the Reference FMUs' model; see model.h (plant/Reference.py). */
#include "model.h"

#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

void fx_model_reset(FxModel *m)
{
    unsigned vr;
    memset(m, 0, sizeof *m);            /* also the padding, so that FMU states compare */
    for (vr = 0; vr < FX_N_VARIABLES; vr++)
        m->v[vr] = fx_variables[vr].start;
}

/* Reference.publish: the outputs at time t. */
static void publish(FxModel *m, double t)
{
    fx_reference_eval(&m->reference, t, &m->v[VR_q_ref], &m->v[VR_qd_ref], &m->v[VR_qdd_ref]);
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
    publish(m, t);
    return 0;
}

/* Reference.do_step: the outputs at t + h. */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    (void)msg;
    (void)size;
    publish(m, t + h);
    return 0;
}

int fx_model_valid(const FxModel *m)
{
    return !m->initialized || fx_reference_valid(&m->reference) == 0;
}
