/* model.h: the Reference FMUs' model (Reference-native.fmu, Reference-fmi3.fmu), the C face
   of plant/Reference/Reference.py and nothing about FMI: the shared glue (fmu_src/glue/) runs it.
   The reference itself is plant/Reference/reference.c, the one the native engine runs. */
#ifndef FXSMC_REFERENCE_MODEL_H
#define FXSMC_REFERENCE_MODEL_H

#include "reference.h"
#include "reference_variables.h"    /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference (variables.h) */
    int initialized;
    FxReference reference;          /* made when initialization ends */
} FxModel;

#include "model_api.h"        /* the glue's contract: reset, initialize, step, valid */

#endif
