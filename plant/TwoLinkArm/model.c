/* model.c: the TwoLinkArm FMUs' model; see model.h. Each function names the Python of
   plant/TwoLinkArm/TwoLinkArm.py it ports. */
#include "model.h"

#include <math.h>
#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* |q| or |q'| from here on is a diverged arm (as the Python face). */
#define DIVERGED 1e12

static const char *const state_names[4] = {"q1", "q2", "qd1", "qd2"};

/* TwoLinkArm.publish: the outputs at time t (the sensor draws its noise here); a host never
   gets a non-finite output from a call that succeeded. 0 or -1. */
static int publish(FxModel *m, double t, char *msg, size_t size)
{
    static const unsigned outputs[] = {VR_q1, VR_q2, VR_qd1, VR_qd2, VR_d1, VR_d2};
    double *v = m->v, y[4];
    fx_arm_measure(&m->sensor, m->x, y);
    v[VR_q1] = y[0];
    v[VR_q2] = y[1];
    v[VR_qd1] = y[2];
    v[VR_qd2] = y[3];
    v[VR_d1] = fx_disturbance(&m->arm.d1, t);
    v[VR_d2] = fx_disturbance(&m->arm.d2, t);
    return fx_check_finite(fx_variables, v, outputs, sizeof outputs / sizeof outputs[0], t,
                           "the output overflowed", msg, size);
}

static void disturbance(FxDisturbance *d, const double *v, unsigned kind, unsigned amplitude,
                        unsigned frequency, unsigned scale)
{
    d->kind = (int)v[kind];
    d->amplitude = v[amplitude];
    d->frequency = v[frequency];
    d->scale = v[scale];
}

/* TwoLinkArm.exit_initialization_mode: table_values, two_link_arm(values), sensor(values),
   initial_state(values), and the outputs at the start time t. */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size)
{
    const double *v = m->v;
    FxArm *a = &m->arm;
    if (fx_check_parameters(fx_variables, FX_N_VARIABLES, v, msg, size))
        return -1;
    a->p.m1 = v[VR_m1];
    a->p.m2 = v[VR_m2];
    a->p.l1 = v[VR_l1];
    a->p.l2 = v[VR_l2];
    a->p.lc1 = v[VR_lc1];
    a->p.lc2 = v[VR_lc2];
    a->p.I1 = v[VR_I1];
    a->p.I2 = v[VR_I2];
    a->p.b1 = v[VR_b1];
    a->p.b2 = v[VR_b2];
    a->p.g = v[VR_g];
    disturbance(&a->d1, v, VR_disturbance1, VR_d_amplitude1, VR_d_frequency1, VR_d_scale1);
    disturbance(&a->d2, v, VR_disturbance2, VR_d_amplitude2, VR_d_frequency2, VR_d_scale2);
    a->max_step = v[VR_arm_max_step];
    a->tau1_max = v[VR_tau1_max];
    a->tau2_max = v[VR_tau2_max];
    /* Sensor: random.Random(int(arm_noise_seed)), 0 <= seed < 2**31 (checked). */
    fx_sensor_init(&m->sensor, v[VR_arm_noise_q], v[VR_arm_noise_qd],
                   (uint32_t)v[VR_arm_noise_seed]);
    m->x[0] = v[VR_q1_0];
    m->x[1] = v[VR_q2_0];
    m->x[2] = v[VR_qd1_0];
    m->x[3] = v[VR_qd2_0];
    m->v[VR_tau1_applied] = m->v[VR_tau2_applied] = 0.0;
    m->initialized = 1;
    return publish(m, t, msg, size);
}

/* TwoLinkArm.do_step: the inputs (held over the step) must be finite; the actuators' tau
   integrated from t to t + h; a state that left |x| < 1e12 has diverged. */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    static const unsigned inputs[] = {VR_tau1, VR_tau2};
    double *v = m->v, tau[2];
    char a[32], b[32];
    unsigned i;
    if (fx_check_finite(fx_variables, v, inputs, sizeof inputs / sizeof inputs[0], t, NULL,
                        msg, size))
        return -1;
    if (fx_check_substeps(h, m->arm.max_step, "arm_max_step", msg, size))
        return -1;
    fx_arm_applied(&m->arm, v[VR_tau1], v[VR_tau2], tau);
    fx_arm_advance(&m->arm, m->x, t, h, tau[0], tau[1]);
    for (i = 0; i < 4; i++) {
        if (!(fabs(m->x[i]) < DIVERGED)) {
            fx_format_number(a, sizeof a, m->x[i]);
            fx_format_number(b, sizeof b, t + h);
            fx_append(msg, size, "%s = %s at t = %s: the arm diverged (|%s| >= 1e12)",
                      state_names[i], a, b, state_names[i]);
            return -1;
        }
    }
    v[VR_tau1_applied] = tau[0];
    v[VR_tau2_applied] = tau[1];
    return publish(m, t + h, msg, size);
}

int fx_model_valid(const FxModel *m)
{
    if (m->initialized && (fx_disturbance_valid(&m->arm.d1) || fx_disturbance_valid(&m->arm.d2)
                           || !(m->arm.max_step > 0.0) || m->sensor.rng.index < 0
                           || m->sensor.rng.index > FX_MT_N))
        return 0;
    return 1;
}
