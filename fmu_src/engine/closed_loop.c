/* closed_loop.c: see closed_loop.h. The loop is fxsmc.engines.inprocess.run, statement by statement:
   at t_k = k h the controller sees the plant's measured samples, the reference at the time
   they were taken and the u the plant applied over the last period; then the plant
   integrates [t_k, t_k + h] with the controller's u (after the actuator limit) held. */
#include "closed_loop.h"

#include <math.h>
#include <stdio.h>

#include "model.h"

/* Every parameter of the controller's variable table, as an FMU host sets them (a Boolean
   as 0/1, a choice's item value 1..N as a double, as the FMU's setters store them);
   fx_model_initialize checks them all. */
static void set_parameters(FxModel *m, const double *values)
{
    unsigned vr;
    for (vr = 0; vr < FX_N_VARIABLES; vr++) {
        const FxVariable *var = &fx_variables[vr];
        if (var->causality != FX_PARAMETER)
            continue;
        fx_model_set(m, vr, var->type == FX_BOOLEAN ? (values[vr] != 0.0) : values[vr]);
    }
}

int fx_closed_loop_run(const double *controller_values, const FxClosedLoop *setup,
                       double *rows, char *msg, size_t size)
{
    const FxManipulator *plant = &setup->plant;
    const double h = setup->step;
    FxModel ctrl;
    FxSensor meter;
    double q = setup->q0, qd = setup->qd0, t, t_sample = 0.0, u_applied = 0.0;
    double q_r, qd_r, qdd_r, qm, qdm, f, *row;
    long k;
    msg[0] = '\0';
    if (fx_disturbance_valid(&plant->d) || fx_reference_valid(&setup->reference)) {
        snprintf(msg, size, "invalid parameter: disturbance or reference choice out of range");
        return FX_LOOP_SETUP;
    }
    fx_model_reset(&ctrl);
    set_parameters(&ctrl, controller_values);
    if (fx_model_initialize(&ctrl, 0.0, msg, size))
        return FX_LOOP_PARAMETER;
    fx_sensor_init(&meter, setup->noise_q, setup->noise_qd, (uint32_t)setup->noise_seed);
    for (k = 0; k <= setup->n_steps; k++) {
        t = (double)k * h;
        fx_reference_eval(&setup->reference, t_sample, &q_r, &qd_r, &qdd_r);
        fx_sensor_measure(&meter, q, qd, &qm, &qdm);      /* what the plant's outputs report */
        f = fx_manipulator_f_nominal(plant, qm, qdm);
        fx_model_set(&ctrl, VR_q, qm);
        fx_model_set(&ctrl, VR_qd, qdm);
        fx_model_set(&ctrl, VR_q_ref, q_r);
        fx_model_set(&ctrl, VR_qd_ref, qd_r);
        fx_model_set(&ctrl, VR_qdd_ref, qdd_r);
        fx_model_set(&ctrl, VR_f, f);
        if (k > 0)                  /* at t = 0 nothing was applied yet: u_applied = None */
            fx_model_set(&ctrl, VR_u_applied, u_applied);
        if (fx_model_step(&ctrl, t, h, msg, size))
            return FX_LOOP_CONTROLLER;
        row = rows + k * FX_CLOSED_LOOP_N_COLUMNS;
        row[0] = t;
        row[1] = qm;
        row[2] = qdm;
        row[3] = q_r;
        row[4] = ctrl.v[VR_e1];
        row[5] = ctrl.v[VR_e2];
        row[6] = ctrl.v[VR_S];
        row[7] = ctrl.v[VR_u];
        row[8] = fx_disturbance(&plant->d, t_sample);
        row[9] = ctrl.v[VR_d_hat];
        row[10] = qd_r;
        row[11] = qdd_r;
        row[12] = f;
        row[13] = k > 0 ? u_applied : 0.0;
        if (k == setup->n_steps)
            break;
        u_applied = fx_manipulator_applied(plant, ctrl.v[VR_u]);
        fx_manipulator_advance(plant, &q, &qd, t, h, u_applied);
        t_sample = t + h;
        if (!(fabs(q) < 1e12 && fabs(qd) < 1e12)) {
            snprintf(msg, size, "the closed loop diverged at t = %g s (|q| = %.3g)", t + h,
                     fabs(q));
            return FX_LOOP_DIVERGED;
        }
    }
    return FX_LOOP_OK;
}

const char *fx_closed_loop_columns(void)
{
    return FX_CLOSED_LOOP_COLUMNS;
}

size_t fx_closed_loop_sizeof(int which)
{
    switch (which) {
    case 0: return sizeof(FxClosedLoop);
    case 1: return sizeof(FxManipulator);
    case 2: return sizeof(FxReference);
    case 3: return sizeof(FxSensor);
    case 4: return FX_N_VARIABLES;
    default: return 0;
    }
}
