/* model.h: the TwoLinkArm FMUs' model (TwoLinkArm-native.fmu, TwoLinkArm-fmi3.fmu), the C
   face of plant/TwoLinkArm/TwoLinkArm.py and nothing about FMI: the shared glue
   (fmu_src/glue/) runs it. The physics is arm.c over dynamics.c, with the single-link
   plant's disturbances and noise (plant/Manipulator/manipulator.c, pyrandom.c). */
#ifndef FXSMC_TWO_LINK_ARM_MODEL_H
#define FXSMC_TWO_LINK_ARM_MODEL_H

#include "arm.h"
#include "arm_variables.h"          /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    /* Made when initialization ends (TwoLinkArm.exit_initialization_mode): */
    int initialized;
    FxArm arm;
    FxSensor sensor;
    double x[4];                    /* the state q1, q2, q1', q2' (the outputs are measured) */
} FxModel;

#include "model_api.h"        /* the glue's contract: reset, initialize, step, valid */

#endif
