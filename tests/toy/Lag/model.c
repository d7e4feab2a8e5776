/* model.c: the Lag toy model; each function ports the method of Lag.py it names. */
#include "model.h"

#include <math.h>
#include <stdio.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* Lag.exit_initialization_mode */
int fx_model_initialize(FxModel *m, double t, char *msg, size_t size)
{
    (void)t;
    if (fx_check_parameters(fx_variables, FX_N_VARIABLES, m->v, msg, size))
        return -1;
    m->v[VR_y] = m->v[VR_y0];
    m->initialized = 1;
    return 0;
}

/* Lag.do_step */
int fx_model_step(FxModel *m, double t, double h, char *msg, size_t size)
{
    double u = m->v[VR_u];
    if (!isfinite(u)) {
        char a[32], b[32];
        fx_format_number(a, sizeof a, u);
        fx_format_number(b, sizeof b, t);
        fx_append(msg, size, "input u = %s at t = %s: must be finite", a, b);
        return -1;
    }
    m->v[VR_y] = u + (m->v[VR_y] - u) * exp(-h / m->v[VR_tau]);
    return 0;
}

int fx_model_valid(const FxModel *m)
{
    return !m->initialized || m->v[VR_tau] > 0.0;
}
