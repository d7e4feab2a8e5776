/* model.h: the Lag toy model (tests/toy/Lag/Lag.py) for the shared glue. */
#ifndef FXSMC_LAG_MODEL_H
#define FXSMC_LAG_MODEL_H

#include "lag_variables.h"          /* generated: VR_*, FX_VARIABLE_TABLE, FX_GUID, ... */

typedef struct {
    double v[FX_N_VARIABLES];       /* every variable by value reference */
    int initialized;
} FxModel;

#include "model_api.h"

#endif
