/* fmu.h: the FMI glue both fronts share (fmi2.c, fmi3.c): the instance, its state machine,
   logging, access to variables by value reference, doStep and FMU states.

   The fronts translate the FMI 2.0 / 3.0 signatures to these calls and say which states
   allow which call (the masks); the glue does the work and reports every failure as
   FX_ERROR with a logged message. It includes no FMI header.

   One glue, several models (as the Modelica Reference FMUs): the glue knows no model's
   variables. Each FMU compiles it with one model's "model.h", which fulfils the contract
   of model_api.h (FxModel, its variable table, fx_model_initialize, _step, _valid; VR_time
   is FMI 3.0's independent variable). */
#ifndef FXSMC_FMU_H
#define FXSMC_FMU_H

#include <stddef.h>

#include "model.h"

/* Numerically equal to fmi2Status and fmi3Status (OK .. Fatal). */
typedef enum { FX_OK = 0, FX_WARNING = 1, FX_DISCARD = 2, FX_ERROR = 3, FX_FATAL = 4 } FxStatus;

/* The states of the co-simulation state machine this FMU has (FMI 2.0: stepComplete is
   FX_STEP_MODE; the FMU never returns pending or discard). Bits, so that masks combine. */
typedef enum {
    FX_INSTANTIATED = 1,
    FX_INITIALIZATION_MODE = 2,
    FX_STEP_MODE = 4,
    FX_TERMINATED = 8,
    FX_ERROR_STATE = 16
} FxMode;

/* Everything an FMU state holds: no pointers, so that it copies and serializes as bytes. */
typedef struct {
    int mode;
    double time;                /* the FMU's current time: the next communication point */
    FxModel model;
} FxState;

/* The front's logger adapter: calls the host's callback (host_logger, cast back to its FMI
   type) with the FMI signature. */
typedef void FxEmit(void (*host_logger)(void), void *host_env, const char *instance_name,
                    FxStatus status, const char *category, const char *message);

typedef struct FxInstance {
    unsigned magic;             /* FX_INSTANCE_MAGIC while alive */
    int fmi_version;            /* 2 or 3 */
    char *name;
    FxEmit *emit;
    void (*host_logger)(void);  /* the host's callback, cast back by the front */
    void *host_env;
    void *(*alloc)(size_t, size_t);
    void (*release)(void *);
    int log_calls;              /* category logCalls enabled */
    /* The FMU states it allocated and the host has not freed: fmi?FreeInstance "frees all
       the memory allocated by the functions of the FMU interface", these too. */
    struct FxSnapshot *snapshots;
    FxState s;
    char message[FX_MESSAGE_SIZE];
} FxInstance;

#define FX_INSTANCE_MAGIC 0x46585331u        /* "FXS1" */

/* Creation: NULL (with a message through emit) on a bad name or token. */
FxInstance *fx_instantiate(int fmi_version, const char *fn, const char *name,
                           const char *token, const char *expected_token, FxEmit *emit,
                           void (*host_logger)(void), void *host_env,
                           void *(*alloc)(size_t, size_t), void (*release)(void *));
void fx_free_instance(FxInstance *inst);

/* Whether inst is a live instance in one of the states of mask; else FX_ERROR, logged. */
FxStatus fx_begin(FxInstance *inst, const char *fn, int mask);
/* Log an error, enter the error state, return FX_ERROR. */
FxStatus fx_fail(FxInstance *inst, const char *fmt, ...);

FxStatus fx_set_debug_logging(FxInstance *inst, const char *fn, int logging_on,
                              size_t n, const char *const categories[]);
FxStatus fx_setup_experiment(FxInstance *inst, const char *fn, double start_time,
                             int stop_time_defined, double stop_time);
FxStatus fx_enter_initialization_mode(FxInstance *inst, const char *fn);
FxStatus fx_exit_initialization_mode(FxInstance *inst, const char *fn);
FxStatus fx_terminate(FxInstance *inst, const char *fn);
FxStatus fx_reset(FxInstance *inst, const char *fn);
FxStatus fx_do_step(FxInstance *inst, const char *fn, double t, double h);

/* One variable each; the front has called fx_begin and checked the pointers. */
FxStatus fx_get_real(FxInstance *inst, const char *fn, unsigned vr, double *value);
FxStatus fx_set_real(FxInstance *inst, const char *fn, unsigned vr, double value);
FxStatus fx_get_boolean(FxInstance *inst, const char *fn, unsigned vr, int *value);
FxStatus fx_set_boolean(FxInstance *inst, const char *fn, unsigned vr, int value);
/* The choices, through fmi2Get/SetInteger and fmi3Get/SetInt32. */
FxStatus fx_get_integer(FxInstance *inst, const char *fn, unsigned vr, long long *value);
FxStatus fx_set_integer(FxInstance *inst, const char *fn, unsigned vr, long long value);
/* A value reference that is not of the type the function handles. */
FxStatus fx_wrong_type(FxInstance *inst, const char *fn, unsigned vr, const char *type);

/* FMU states: a snapshot is an allocated copy of FxState (from the host's allocator). */
FxStatus fx_get_state(FxInstance *inst, const char *fn, void **state);
FxStatus fx_set_state(FxInstance *inst, const char *fn, void *state);
FxStatus fx_free_state(FxInstance *inst, const char *fn, void **state);
size_t fx_serialized_size(void);
FxStatus fx_serialize(FxInstance *inst, const char *fn, void *state, unsigned char *bytes,
                      size_t size);
FxStatus fx_deserialize(FxInstance *inst, const char *fn, const unsigned char *bytes,
                        size_t size, void **state);

FxStatus fx_not_supported(FxInstance *inst, const char *fn);

#endif
