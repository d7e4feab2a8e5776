/* model.h: the ComputedTorque FMUs' model (ComputedTorque-native.fmu, ComputedTorque-fmi3.fmu),
   the C face of plant/ComputedTorque/ComputedTorque.py and nothing about FMI: the shared
   glue (fmu_src/glue/) runs it. The law is torque.c over plant/TwoLinkArm/dynamics.c. */
#ifndef FXSMC_COMPUTED_TORQUE_MODEL_H
#define FXSMC_COMPUTED_TORQUE_MODEL_H

#include "torque.h"
#include "torque_variables.h"       /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    /* Made when initialization ends (ComputedTorque.exit_initialization_mode): */
    int initialized;
    FxLinks nominal;
    int feedthrough;                /* v_applied_feedthrough */
    double last[5];                 /* v1, v2, q2, tau1, tau2 of the last step */
    double tau_last[2];             /* lagged mode: our tau of the last step, */
    double tau_before[2];           /* and of the one before (start: our start tau) */
} FxModel;

/* ComputedTorque.publish_applied: v1_applied, v2_applied of the last step and the torques
   the arm applied over it (the inputs tau1_applied, tau2_applied). */
static inline void fx_torque_publish_applied(FxModel *m)
{
    double w[2];
    fx_torque_v_applied(&m->nominal, m->last[0], m->last[1], m->last[2], m->last[3],
                        m->last[4], m->v[VR_tau1_applied], m->v[VR_tau2_applied], w);
    m->v[VR_v1_applied] = w[0];
    m->v[VR_v2_applied] = w[1];
}

/* ComputedTorque.set_real: v1_applied, v2_applied depend directly on tau1_applied and
   tau2_applied (ModelStructure), so setting one after initialization recomputes them. */
#define FX_MODEL_HAS_SET
static inline void fx_model_set(FxModel *m, unsigned vr, double value)
{
    m->v[vr] = value;
    if (m->initialized && m->feedthrough && (vr == VR_tau1_applied || vr == VR_tau2_applied))
        fx_torque_publish_applied(m);
}

#include "model_api.h"        /* the glue's contract: reset, initialize, step, valid */

#endif
