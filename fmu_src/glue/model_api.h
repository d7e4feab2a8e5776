/* model_api.h: the contract between the glue and a model, declared once for every model.

   A model's model.h defines, before it includes this file:
     - its generated variable header (FX_N_VARIABLES, VR_*, FX_VARIABLE_TABLE, FX_GUID,
       FX_INSTANTIATION_TOKEN);
     - FxModel, a plain struct without pointers whose member double v[FX_N_VARIABLES]
       holds every variable by value reference (a Boolean as 0/1, a choice as 1..N), so
       that an FMU state is a copy of it;
     - optionally fx_model_set, with FX_MODEL_HAS_SET defined, when setting a variable does
       more than store it (the controller's u_applied and retuning).
   Its model.c defines fx_variables (= FX_VARIABLE_TABLE) and the three functions below;
   the glue (fmu.c) and the native engine (fmu_src/engine/) call nothing else. */
#ifndef FXSMC_MODEL_API_H
#define FXSMC_MODEL_API_H

#include <stddef.h>
#include <string.h>

#include "variables.h"

/* Indexed by value reference. */
extern const FxVariable fx_variables[FX_N_VARIABLES];

/* Start values, no model made yet (state Instantiated); the padding zeroed too, so that
   FMU states compare byte for byte. */
static inline void fx_model_reset(FxModel *m)
{
    unsigned vr;
    memset(m, 0, sizeof *m);
    for (vr = 0; vr < FX_N_VARIABLES; vr++)
        m->v[vr] = fx_variables[vr].start;
}

#ifndef FX_MODEL_HAS_SET
/* Setting a variable (after the glue's checks that the host may). Inline: the host calls
   it for every input at every step. */
static inline void fx_model_set(FxModel *m, unsigned vr, double value)
{
    m->v[vr] = value;
}
#endif

/* exitInitializationMode at time t: check the parameters, make the model. 0, or -1 with a
   message naming each bad parameter and its valid range. */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size);

/* doStep from communication point t over h: check the inputs, step, set the outputs. 0, or
   -1 with a message naming the quantity, its value and t. */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size);

/* Whether a (deserialized) FxModel is one this code can run without undefined behaviour. */
int fx_model_valid(const FxModel *m);

#endif
