/* model.h: the Reference FMUs' model (Reference-native.fmu, Reference-fmi3.fmu), the C face
   of plant/Reference.py and nothing about FMI: the shared glue (fmu_src/native/) runs it.
   The reference itself is plant/native/reference.c, the one the native engine runs. */
#ifndef FXSMC_REFERENCE_MODEL_H
#define FXSMC_REFERENCE_MODEL_H

#include "reference.h"
#include "variables.h"
#include "reference_variables.h"    /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

/* Indexed by value reference. */
extern const FxVariable fx_variables[FX_N_VARIABLES];

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    int initialized;
    FxReference reference;          /* made when initialization ends */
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
