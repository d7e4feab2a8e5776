/* model.h: the Manipulator FMUs' model (Manipulator-native.fmu, Manipulator-fmi3.fmu), the
   C face of plant/Manipulator.py and nothing about FMI: the shared glue (fmu_src/native/)
   runs it. The physics is plant/native/manipulator.c, the one the native engine runs. */
#ifndef FXSMC_MANIPULATOR_MODEL_H
#define FXSMC_MANIPULATOR_MODEL_H

#include "manipulator.h"
#include "variables.h"
#include "manipulator_variables.h"  /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

/* Indexed by value reference. */
extern const FxVariable fx_variables[FX_N_VARIABLES];

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    /* Made when initialization ends (Manipulator.exit_initialization_mode): */
    int initialized;
    FxManipulator plant;
    FxSensor sensor;
    double x, xd;                   /* the state q, q' (the outputs q, qd are measured) */
} FxModel;

/* The model API of fmu_src/native/fmu.h. */
void fx_model_reset(FxModel *m);
static inline void fx_model_set(FxModel *m, unsigned vr, double value)
{
    m->v[vr] = value;
}
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size);
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size);
int fx_model_valid(const FxModel *m);

#endif
