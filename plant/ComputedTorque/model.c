/* model.c: the ComputedTorque FMUs' model; see model.h. Each function names the Python of
   plant/ComputedTorque/ComputedTorque.py it ports. */
#include "model.h"

#include <math.h>
#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* ComputedTorque.exit_initialization_mode: table_values, computed_torque(values), nothing
   commanded yet. */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size)
{
    const double *v = m->v;
    FxLinks *p = &m->nominal;
    (void)t;
    if (fx_check_parameters(fx_variables, FX_N_VARIABLES, v, msg, size))
        return -1;
    p->m1 = v[VR_m1_nominal];
    p->m2 = v[VR_m2_nominal];
    p->l1 = v[VR_l1_nominal];
    p->l2 = v[VR_l2_nominal];
    p->lc1 = v[VR_lc1_nominal];
    p->lc2 = v[VR_lc2_nominal];
    p->I1 = v[VR_I1_nominal];
    p->I2 = v[VR_I2_nominal];
    p->b1 = v[VR_b1_nominal];
    p->b2 = v[VR_b2_nominal];
    p->g = v[VR_g_nominal];
    m->feedthrough = v[VR_v_applied_feedthrough] != 0.0;
    memset(m->last, 0, sizeof m->last);
    m->tau_last[0] = m->tau_before[0] = v[VR_tau1];
    m->tau_last[1] = m->tau_before[1] = v[VR_tau2];
    m->initialized = 1;
    return 0;
}

/* ComputedTorque.do_step: the inputs must be finite; tau for the v, q, q' at t, held by
   the arm until t + h; then v_applied of this step and the inputs tau_applied (lagged
   mode, v_applied_feedthrough = false: and the tau_applied a Jacobi arm will have
   integrated, our last tau plus the limit's last reported difference); the outputs must be
   finite (valid parameters and inputs can still overflow them: m1_nominal =
   1e308). */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    static const unsigned inputs[] = {VR_v1, VR_v2, VR_q1, VR_q2, VR_qd1, VR_qd2,
                                      VR_tau1_applied, VR_tau2_applied};
    static const unsigned outputs[] = {VR_tau1, VR_tau2, VR_v1_applied, VR_v2_applied};
    double *v = m->v, tau[2];
    (void)h;
    if (fx_check_finite(fx_variables, v, inputs, sizeof inputs / sizeof inputs[0], t, NULL,
                        msg, size))
        return -1;
    fx_torque_tau(&m->nominal, v[VR_v1], v[VR_v2], v[VR_q1], v[VR_q2], v[VR_qd1], v[VR_qd2],
                  tau);
    v[VR_tau1] = tau[0];
    v[VR_tau2] = tau[1];
    m->last[0] = v[VR_v1];
    m->last[1] = v[VR_v2];
    m->last[2] = v[VR_q2];
    m->last[3] = tau[0];
    m->last[4] = tau[1];
    if (m->feedthrough) {
        fx_torque_publish_applied(m);
    } else {
        /* lagged: applied = our last tau (what a Jacobi arm integrates next) plus the
           limit's difference the arm reported for the tau before it */
        double w[2];
        double a1 = m->tau_last[0] + (v[VR_tau1_applied] - m->tau_before[0]);
        double a2 = m->tau_last[1] + (v[VR_tau2_applied] - m->tau_before[1]);
        fx_torque_v_applied(&m->nominal, m->last[0], m->last[1], m->last[2], m->last[3],
                            m->last[4], a1, a2, w);
        v[VR_v1_applied] = w[0];
        v[VR_v2_applied] = w[1];
        memcpy(m->tau_before, m->tau_last, sizeof m->tau_last);
        m->tau_last[0] = tau[0];
        m->tau_last[1] = tau[1];
    }
    return fx_check_finite(fx_variables, v, outputs, sizeof outputs / sizeof outputs[0], t,
                           "the output overflowed", msg, size);
}

int fx_model_valid(const FxModel *m)
{
    (void)m;
    return 1;
}
