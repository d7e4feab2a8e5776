/* model.c: the Manipulator FMUs' model; see model.h. Each function names the Python of
   plant/Manipulator/Manipulator.py it ports. */
#include "model.h"

#include <math.h>
#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* |q| or |q'| from here on is a diverged plant (as the Python face). */
#define DIVERGED 1e12

/* Manipulator.publish: the outputs at time t (the sensor draws its noise here). Valid
   parameters can still overflow them (noise_q = 1e308, n_nominal = 1e308 with q = 1): a
   host never gets a non-finite output from a call that succeeded. 0 or -1. */
static int publish(FxModel *m, double t, char *msg, size_t size)
{
    static const unsigned outputs[] = {VR_q, VR_qd, VR_d, VR_f_nominal};
    double *v = m->v;
    char a[32], b[32], c[32], d[32];
    unsigned i;
    fx_sensor_measure(&m->sensor, m->x, m->xd, &v[VR_q], &v[VR_qd]);
    v[VR_d] = fx_disturbance(&m->plant.d, t) + v[VR_d_ext];
    v[VR_f_nominal] = fx_manipulator_f_nominal(&m->plant, v[VR_q], v[VR_qd]);
    for (i = 0; i < sizeof outputs / sizeof outputs[0]; i++) {
        if (!isfinite(v[outputs[i]])) {
            fx_format_number(a, sizeof a, v[outputs[i]]);
            fx_format_number(b, sizeof b, t);
            fx_format_number(c, sizeof c, m->x);
            fx_format_number(d, sizeof d, m->xd);
            fx_append(msg, size, "%s = %s at t = %s: the output overflowed (state q = %s, "
                      "qd = %s)", fx_variables[outputs[i]].name, a, b, c, d);
            return -1;
        }
    }
    return 0;
}

/* Manipulator.exit_initialization_mode: table_values, manipulator(values), sensor(values),
   the state from q0, qd0, and the outputs at the start time t. */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size)
{
    const double *v = m->v;
    FxManipulator *p = &m->plant;
    if (fx_check_parameters(fx_variables, FX_N_VARIABLES, v, msg, size))
        return -1;
    p->m = v[VR_m];
    p->b_viscous = v[VR_b_viscous];
    p->n = v[VR_n];
    p->m_nominal = v[VR_m_nominal];
    p->b_viscous_nominal = v[VR_b_viscous_nominal];
    p->n_nominal = v[VR_n_nominal];
    p->max_step = v[VR_max_step];
    p->u_max = v[VR_actuator_u_max];
    p->d.kind = (int)v[VR_disturbance];
    p->d.amplitude = v[VR_d_amplitude];
    p->d.frequency = v[VR_d_frequency];
    p->d.scale = v[VR_d_scale];
    /* Sensor: random.Random(int(noise_seed)), 0 <= noise_seed < 2**31 (checked). */
    fx_sensor_init(&m->sensor, v[VR_noise_q], v[VR_noise_qd], (uint32_t)v[VR_noise_seed]);
    m->x = v[VR_q0];
    m->xd = v[VR_qd0];
    m->v[VR_u_applied] = 0.0;
    m->initialized = 1;
    return publish(m, t, msg, size);
}

/* Manipulator.do_step: the inputs (held over the step) must be finite; the actuator's u
   plus d_ext integrated from t to t + h; a state that left |x| < 1e12 has diverged. */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    static const unsigned inputs[] = {VR_u, VR_d_ext};
    double *v = m->v, u;
    char a[32], b[32];
    if (fx_check_finite(fx_variables, v, inputs, sizeof inputs / sizeof inputs[0], t, NULL,
                        msg, size))
        return -1;
    if (fx_check_substeps(h, m->plant.max_step, "max_step", msg, size))
        return -1;
    u = fx_manipulator_applied(&m->plant, v[VR_u]);
    fx_manipulator_advance(&m->plant, &m->x, &m->xd, t, h, u + v[VR_d_ext]);
    if (!(fabs(m->x) < DIVERGED && fabs(m->xd) < DIVERGED)) {
        int position = !(fabs(m->x) < DIVERGED);
        fx_format_number(a, sizeof a, position ? m->x : m->xd);
        fx_format_number(b, sizeof b, t + h);
        fx_append(msg, size, "%s = %s at t = %s: the manipulator diverged (|%s| >= 1e12)",
                  position ? "q" : "qd", a, b, position ? "q" : "qd");
        return -1;
    }
    v[VR_u_applied] = u;
    return publish(m, t + h, msg, size);
}

int fx_model_valid(const FxModel *m)
{
    if (m->initialized && (fx_disturbance_valid(&m->plant.d) || !(m->plant.max_step > 0.0)
                           || m->sensor.rng.index < 0 || m->sensor.rng.index > FX_MT_N))
        return 0;
    return 1;
}
