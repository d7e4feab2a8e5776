/* closed_loop.h: the whole sampled-data closed loop of fxsmc.engines.inprocess.run in C, one call
   per run: the controller of fmu_src/controller/model.c (the native FMUs' model code,
   through its fx_model_* API), the plant of plant/Manipulator/ and the reference of
   plant/Reference/, and the measurement noise.
   The engine `--engine native` (fxsmc.engines.native) calls it through ctypes. */
#ifndef FXSMC_CLOSED_LOOP_H
#define FXSMC_CLOSED_LOOP_H

#include <stddef.h>

#include "manipulator.h"
#include "reference.h"

/* The plant's, the reference's and the simulation's rows of the parameter table. */
typedef struct {
    FxManipulator plant;
    FxReference reference;
    double noise_q, noise_qd, noise_seed;
    double q0, qd0;
    double step;                /* h */
    long n_steps;               /* fxsmc.engines.inprocess.steps */
} FxClosedLoop;

/* The columns of a trace row: fxsmc.engines.inprocess.COLUMNS + INPUT_COLUMNS (Python checks). */
#define FX_CLOSED_LOOP_COLUMNS \
    "time,q,qd,q_ref,e1,e2,S,u,d,d_hat,qd_ref,qdd_ref,f,u_applied"
#define FX_CLOSED_LOOP_N_COLUMNS 14

enum {
    FX_LOOP_OK = 0,
    FX_LOOP_PARAMETER = 1,      /* a controller parameter is invalid (initialization) */
    FX_LOOP_CONTROLLER = 2,     /* the controller's step failed (input, overflow) */
    FX_LOOP_DIVERGED = 3,       /* the plant left |q|, |q'| < 1e12 */
    FX_LOOP_SETUP = 4           /* a plant or reference choice out of range */
};

/* Run fxsmc.engines.inprocess.run: controller_values holds the controller's parameters by value
   reference of fxsmc_variables.h (Reals, Booleans as 0/1, choices as their 1-based
   position); rows receives (n_steps + 1) rows of FX_CLOSED_LOOP_N_COLUMNS. Returns
   FX_LOOP_OK, or an error code with a message naming the quantity in msg. */
int fx_closed_loop_run(const double *controller_values, const FxClosedLoop *setup,
                       double *rows, char *msg, size_t size);

/* For the Python side's layout checks. */
const char *fx_closed_loop_columns(void);
size_t fx_closed_loop_sizeof(int which);   /* 0 FxClosedLoop, 1 FxManipulator, 2 FxReference,
                                              3 FxSensor, 4 number of controller variables */

#endif
