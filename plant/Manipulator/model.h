/* model.h: the Manipulator FMUs' model (Manipulator-native.fmu, Manipulator-fmi3.fmu), the
   C face of plant/Manipulator/Manipulator.py and nothing about FMI: the shared glue (fmu_src/glue/)
   runs it. The physics is plant/Manipulator/manipulator.c, the one the native engine runs. */
#ifndef FXSMC_MANIPULATOR_MODEL_H
#define FXSMC_MANIPULATOR_MODEL_H

#include "manipulator.h"
#include "manipulator_variables.h"  /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    /* Made when initialization ends (Manipulator.exit_initialization_mode): */
    int initialized;
    FxManipulator plant;
    FxSensor sensor;
    double x, xd;                   /* the state q, q' (the outputs q, qd are measured) */
} FxModel;

#include "model_api.h"        /* the glue's contract: reset, initialize, step, valid */

#endif
