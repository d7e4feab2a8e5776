/* model.c: the law, the observer, saturation, the sampled-data step and the parameter
   checks of FixedTimeSMC; see model.h. Each function names the Python it ports. */
#include "model.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const FxVariable fx_variables[FX_N_VARIABLES] = FX_VARIABLE_TABLE;

/* -- libm as CPython calls it ----------------------------------------------------------------
   math.sin, math.cos and float ** float call the C library's sin, cos and pow. Calling them
   through these read-only volatile pointers keeps a compiler from folding sin(2.0) at compile
   time or turning pow(x, 2.0) into x*x, whatever the compiler flags: both can differ from
   libm in the last bit, and bit-equality with the Python library needs the same calls. */
static double (*volatile const libm_sin)(double) = sin;
static double (*volatile const libm_pow)(double, double) = pow;

/* The errors CPython raises from x ** y (first one wins, as the first raise in Python). */
enum { PY_OK, PY_ZERO_DIVISION, PY_OVERFLOW, PY_DOMAIN };

static const char *py_error_text(int pe)
{
    switch (pe) {
    case PY_ZERO_DIVISION: return "0.0 cannot be raised to a negative power";
    case PY_OVERFLOW: return "(34, 'Numerical result out of range')";
    default: return "(33, 'Numerical argument out of domain')";
    }
}

/* CPython's float_pow (Objects/floatobject.c) for the library's bases, which are all >= 0:
   pow() with its special cases and errno handling; an error sets *pe (if not yet set). */
static double py_pow(double x, double y, int *pe)
{
    double r;
    int err;
    if (y == 0.0)
        return 1.0;
    if (!isfinite(x) || !isfinite(y))
        return libm_pow(x, y);          /* CPython's special values equal C99's pow here */
    if (x == 0.0) {
        if (y < 0.0 && *pe == PY_OK)
            *pe = PY_ZERO_DIVISION;
        return 0.0;
    }
    if (x == 1.0)
        return 1.0;
    errno = 0;
    r = libm_pow(x, y);
    err = errno;
    if (err == 0 && isinf(r))           /* _Py_ADJUST_ERANGE1 */
        err = ERANGE;
    else if (err == ERANGE && r == 0.0)
        err = 0;
    if (err != 0 && *pe == PY_OK)
        *pe = err == ERANGE ? PY_OVERFLOW : PY_DOMAIN;
    return r;
}

/* -- messages --------------------------------------------------------------------------------- */
static void append(char *msg, size_t size, const char *fmt, ...)
{
    size_t used = strlen(msg);
    va_list ap;
    if (used + 1 >= size)
        return;
    va_start(ap, fmt);
    vsnprintf(msg + used, size - used, fmt, ap);
    va_end(ap);
}

void fx_py_repr(char *buf, size_t size, double x)
{
    /* repr(float): the shortest digits that read back as x, in fixed notation when the
       decimal exponent is in [-4, 16), else d.ddde+XX (Python/pystrtod.c, mode 'r'). */
    char e[40], digits[24], out[48];
    int p, exp10, n = 0, decpt, i;
    const char *c;
    char *o = out;
    if (isnan(x)) { snprintf(buf, size, "nan"); return; }
    if (isinf(x)) { snprintf(buf, size, x > 0 ? "inf" : "-inf"); return; }
    for (p = 1; p <= 17; p++) {
        snprintf(e, sizeof e, "%.*e", p - 1, x);
        if (strtod(e, NULL) == x)
            break;
    }
    c = e;
    if (*c == '-') { *o++ = '-'; c++; }
    for (; *c && *c != 'e'; c++)
        if (*c >= '0' && *c <= '9')
            digits[n++] = *c;
    exp10 = (int)strtol(c + 1, NULL, 10);
    while (n > 1 && digits[n - 1] == '0')
        n--;
    decpt = exp10 + 1;
    if (decpt <= -4 || decpt > 16) {
        *o++ = digits[0];
        if (n > 1) {
            *o++ = '.';
            for (i = 1; i < n; i++) *o++ = digits[i];
        }
        sprintf(o, "e%c%02d", exp10 < 0 ? '-' : '+', abs(exp10));
    } else if (decpt <= 0) {
        *o++ = '0'; *o++ = '.';
        for (i = 0; i < -decpt; i++) *o++ = '0';
        for (i = 0; i < n; i++) *o++ = digits[i];
        *o = '\0';
    } else {
        for (i = 0; i < decpt; i++) *o++ = i < n ? digits[i] : '0';
        *o++ = '.';
        if (n <= decpt) *o++ = '0';
        for (i = decpt; i < n; i++) *o++ = digits[i];
        *o = '\0';
    }
    snprintf(buf, size, "%s", out);
}

/* -- fxsmc.functions: Xi (3.1), Phi (3.15), sig ----------------------------------------------- */
/* Denominator shared by k1 and k2 in (3.2). */
static double gains_D(int *pe)
{
    return 2.0 * libm_sin(2.0) - py_pow(libm_sin(1.0), 2.0, pe);
}

/* xi_gains: (3.2), k1 and k2 that make Xi and Xi' continuous at |y| = 1. */
static int xi_gains(double k3, double *k1, double *k2, int *pe, char *msg, size_t size)
{
    double D;
    char num[32];
    if (!(k3 > 0.0) || isinf(k3)) {
        fx_py_repr(num, sizeof num, k3);
        append(msg, size, "invalid parameter: k3 = %s: must be a finite number > 0", num);
        return -1;
    }
    D = gains_D(pe);
    *k1 = 1.4 * k3 / D;
    *k2 = (libm_sin(2.0) - 1.2 * py_pow(libm_sin(1.0), 2.0, pe)) / D * k3;
    return 0;
}

/* phi_gains: (3.16), k4 and k5 that make Phi and Phi' continuous at |y| = sigma (both < 0). */
static int phi_gains(double sigma, double k1, double *k4, double *k5, int *pe, char *msg,
                     size_t size)
{
    double s2, c;
    char num[32];
    if (!(0.0 < sigma && sigma < 1.0)) {
        fx_py_repr(num, sizeof num, sigma);
        append(msg, size, "invalid parameter: sigma = %s: must be in (0, 1)", num);
        return -1;
    }
    s2 = py_pow(libm_sin(sigma), 2.0, pe);
    c = s2 - sigma * libm_sin(2.0 * sigma);
    *k4 = sigma * (s2 / c + 1.0);
    *k5 = k1 * c / py_pow(sigma, 2.0, pe);
    return 0;
}

static int make_xi(FxXi *xi, double k3, int *pe, char *msg, size_t size)
{
    xi->k3 = k3;
    return xi_gains(k3, &xi->k1, &xi->k2, pe, msg, size);
}

static int make_phi(FxPhi *phi, double sigma, double k3, int *pe, char *msg, size_t size)
{
    phi->sigma = sigma;
    phi->k3 = k3;
    if (xi_gains(k3, &phi->k1, &phi->k2, pe, msg, size)
        || phi_gains(sigma, phi->k1, &phi->k4, &phi->k5, pe, msg, size))
        return -1;
    phi->sigma2 = py_pow(sigma, 2.0, pe);
    phi->two_over_s = 2.0 / sigma;
    phi->slope_a = -2.0 * phi->k2 / phi->sigma2;
    phi->slope_0 = phi->k2 * (2.0 / sigma + 1.0);
    phi->k4k5 = phi->k4 * phi->k5;
    phi->two_k5 = 2.0 * phi->k5;
    return 0;
}

/* Xi.value: k1 sin^2|y| + k2(|y| + 1) below |y| = 1, k3 |y|^(6/5) above. */
static double xi_value(const FxXi *x, double y, int *pe)
{
    double a = fabs(y);
    if (a < 1.0)
        return x->k1 * py_pow(libm_sin(a), 2.0, pe) + x->k2 * (a + 1.0);
    return x->k3 * py_pow(a, 1.2, pe);
}

/* Xi.slope: dXi/d|y| (the bracket of (3.13)). */
static double xi_slope(const FxXi *x, double y, int *pe)
{
    double a = fabs(y);
    if (a < 1.0)
        return x->k1 * libm_sin(2.0 * a) + x->k2;
    return 1.2 * x->k3 * py_pow(a, 0.2, pe);
}

/* Phi.value: Xi with the jump at 0 replaced by a quadratic below |y| = sigma:
   k2 a (-a/s^2 + 2/s + 1) + k5 a (k4 - a). */
static double phi_value(const FxPhi *p, double y, int *pe)
{
    double a = fabs(y);
    if (a < p->sigma)
        return p->k2 * a * (-a / p->sigma2 + p->two_over_s + 1.0) + p->k5 * a * (p->k4 - a);
    if (a < 1.0)
        return p->k1 * py_pow(libm_sin(a), 2.0, pe) + p->k2 * (a + 1.0);
    return p->k3 * py_pow(a, 1.2, pe);
}

/* Phi.slope: dPhi/d|y| (the bracket of (3.26), without its factor e2):
   -2 k2/s^2 a + k2 (2/s + 1) + k4 k5 - 2 k5 a. */
static double phi_slope(const FxPhi *p, double y, int *pe)
{
    double a = fabs(y);
    if (a < p->sigma)
        return p->slope_a * a + p->slope_0 + p->k4k5 - p->two_k5 * a;
    if (a < 1.0)
        return p->k1 * libm_sin(2.0 * a) + p->k2;
    return 1.2 * p->k3 * py_pow(a, 0.2, pe);
}

/* _odd: sign(y) f(y), with sign(0) = 0. */
static double xi_odd(const FxXi *x, double y, int *pe)
{
    if (y > 0.0) return xi_value(x, y, pe);
    if (y < 0.0) return -xi_value(x, y, pe);
    return 0.0;
}

static double phi_odd(const FxPhi *p, double y, int *pe)
{
    if (y > 0.0) return phi_value(p, y, pe);
    if (y < 0.0) return -phi_value(p, y, pe);
    return 0.0;
}

/* sig: sig(y)^p = |y|^p sign(y). */
static double sig(double y, double p, int *pe)
{
    return y != 0.0 ? copysign(py_pow(fabs(y), p, pe), y) : 0.0;
}

/* -- fxsmc.controllers ------------------------------------------------------------------------ */
/* SmoothedPower: sig(e)^p with, below |e| = xi, its C1 quadratic ka e + kb sig(e)^2. */
static void make_smoothed_power(FxSmoothedPower *sp, double p, double xi, int *pe)
{
    sp->p = p;
    sp->xi = xi;
    sp->ka = (2.0 - p) * py_pow(xi, p - 1.0, pe);
    sp->kb = (p - 1.0) * py_pow(xi, p - 2.0, pe);
}

static double sp_value(const FxSmoothedPower *sp, double e, int *pe)
{
    double square;
    if (fabs(e) < sp->xi) {
        square = sig(e, 2.0, pe);
        return sp->ka * e + sp->kb * square;
    }
    return sig(e, sp->p, pe);
}

static double sp_slope(const FxSmoothedPower *sp, double e, int *pe)
{
    double a = fabs(e);
    if (a < sp->xi)
        return sp->ka + 2.0 * sp->kb * a;
    return sp->p * py_pow(a, sp->p - 1.0, pe);
}

/* Proposed: (3.24) S = e2 + λ1 sign(e1)Φ(e1);
   (3.25) u = -(1/b)[f + d̂ - q̈r + λ1 Φ'(|e1|) e2 + (γ + λ2) sign(S)Φ(S)],
   with the derivative term corrected (paper-notes item 1); as_printed keeps sign(e1)·(3.26). */
static double law_proposed(const FxProposed *P, double e1, double e2, double qdd_ref,
                           double f, double b, double d_hat, double *S_out, int *pe)
{
    double S, surface_rate, reach;
    S = e2 + P->lambda1 * phi_odd(&P->phi, e1, pe);                     /* (3.24) */
    surface_rate = P->lambda1 * phi_slope(&P->phi, e1, pe) * e2;         /* d/dt λ1 sign(e1)Φ(e1) */
    if (P->as_printed && e1 < 0.0)
        surface_rate = -surface_rate;                                    /* sign(e1)·(3.26) */
    reach = phi_odd(&P->phi, S, pe);
    *S_out = S;
    return -(f + d_hat - qdd_ref + surface_rate + P->gain_S * reach) / b;   /* (3.25) */
}

/* Discontinuous: (3.12) with S1 = e2 + λ1 sign(e1)Ξ(e1) and the term λ1 Ξ'(|e1|) e2. */
static double law_discontinuous(const FxDiscontinuous *D, double e1, double e2, double qdd_ref,
                                double f, double b, double d_hat, double *S_out, int *pe)
{
    double S, slope, reach;
    S = e2 + D->lambda1 * xi_odd(&D->xi, e1, pe);
    slope = xi_slope(&D->xi, e1, pe);
    reach = xi_odd(&D->xi, S, pe);
    *S_out = S;
    return -(f + d_hat - qdd_ref + D->lambda1 * slope * e2 + D->gain_S * reach) / b;  /* (3.12) */
}

/* Li: s = e2 + k1 sig(e1)^α1 + k2 sig(e1)^α2 (sig^α1 smoothed below ξ),
   u = (1/b)[-f - d̂ + q̈r - e2(k1 α1|e1|^(α1-1) + k2 α2|e1|^(α2-1)) - k3 sig(s)^r1 - k4 sig(s)^r2]. */
static double law_li(const FxLi *L, double e1, double e2, double qdd_ref, double f, double b,
                     double d_hat, double *S_out, int *pe)
{
    double low, high, s, low_rate, high_rate, rate, reach1, reach2;
    low = sp_value(&L->low, e1, pe);
    high = sig(e1, L->alpha2, pe);
    s = e2 + L->k1 * low + L->k2 * high;
    low_rate = sp_slope(&L->low, e1, pe);
    high_rate = py_pow(fabs(e1), L->alpha2 - 1.0, pe);
    rate = e2 * (L->k1 * low_rate + L->k2 * L->alpha2 * high_rate);
    reach1 = sig(s, L->r1, pe);
    reach2 = sig(s, L->r2, pe);
    *S_out = s;
    return (-f - d_hat + qdd_ref - rate - L->k3 * reach1 - L->k4 * reach2) / b;
}

static double law_eval(const FxLaw *law, double e1, double e2, double qdd_ref, double f,
                       double b, double d_hat, double *S, int *pe)
{
    switch (law->kind) {
    case FX_LAW_PROPOSED_DISCONTINUOUS:
        return law_discontinuous(&law->discontinuous, e1, e2, qdd_ref, f, b, d_hat, S, pe);
    case FX_LAW_LI:
    case FX_LAW_LIU:
        return law_li(&law->li, e1, e2, qdd_ref, f, b, d_hat, S, pe);
    default:
        return law_proposed(&law->proposed, e1, e2, qdd_ref, f, b, d_hat, S, pe);
    }
}

/* The law of the enumeration value of 'controller' (1..N), or -1. */
static int controller_index(double value)
{
    if (!(value >= 1.0 && value <= FX_N_CONTROLLERS) || value != (double)(int)value)
        return -1;
    return (int)value - 1;
}

/* The C1 replacement's ka, kb overflow for tiny xi (Python raises OverflowError there). */
static int smoothed_power_failed(int pe, const char *p_name, double p, const char *xi_name,
                                 double xi, char *msg, size_t size)
{
    char a[32], b[32];
    if (pe == PY_OK)
        return 0;
    fx_py_repr(a, sizeof a, p);
    fx_py_repr(b, sizeof b, xi);
    append(msg, size, "invalid parameter: %s = %s, %s = %s: the constants ka, kb of the C1 "
           "replacement below %s cannot be computed (%s)", p_name, a, xi_name, b, xi_name,
           py_error_text(pe));
    return -1;
}

/* make_law: the law named by the parameter 'controller', with its gains. */
static int make_law(FxModel *m, char *msg, size_t size)
{
    const double *v = m->v;
    FxLaw *law = &m->law;
    int pe = PY_OK;
    law->kind = controller_index(v[VR_controller]);
    switch (law->kind) {
    case FX_LAW_PROPOSED:
    case FX_LAW_PROPOSED_AS_PRINTED:
        law->proposed.lambda1 = v[VR_lambda1];
        law->proposed.gain_S = v[VR_gamma] + v[VR_lambda2];   /* γ and λ2 act on one term */
        law->proposed.as_printed = law->kind == FX_LAW_PROPOSED_AS_PRINTED;
        return make_phi(&law->proposed.phi, v[VR_sigma], v[VR_k3], &pe, msg, size);
    case FX_LAW_PROPOSED_DISCONTINUOUS:
        law->discontinuous.lambda1 = v[VR_lambda1];
        law->discontinuous.gain_S = v[VR_gamma] + v[VR_lambda2];
        return make_xi(&law->discontinuous.xi, v[VR_k3], &pe, msg, size);
    case FX_LAW_LI:
        law->li.k1 = v[VR_li_k1];
        law->li.k2 = v[VR_li_k2];
        law->li.k3 = v[VR_li_k3];
        law->li.k4 = v[VR_li_k4];
        make_smoothed_power(&law->li.low, v[VR_li_alpha1], v[VR_li_xi], &pe);
        law->li.alpha2 = v[VR_li_alpha2];
        law->li.r1 = v[VR_li_r1];
        law->li.r2 = v[VR_li_r2];
        return smoothed_power_failed(pe, "li_alpha1", v[VR_li_alpha1], "li_xi", v[VR_li_xi],
                                     msg, size);
    case FX_LAW_LIU:
        law->li.k1 = v[VR_liu_k1];
        law->li.k2 = v[VR_liu_k2];
        law->li.k3 = v[VR_liu_c1];
        law->li.k4 = v[VR_liu_c2];
        make_smoothed_power(&law->li.low, v[VR_liu_alpha], v[VR_liu_xi], &pe);
        law->li.alpha2 = v[VR_liu_beta];
        law->li.r1 = v[VR_liu_r1];
        law->li.r2 = v[VR_liu_r2];
        return smoothed_power_failed(pe, "liu_alpha", v[VR_liu_alpha], "liu_xi", v[VR_liu_xi],
                                     msg, size);
    default:                                                  /* checked before */
        append(msg, size, "invalid parameter: unknown controller");
        return -1;
    }
}

/* saturate: |u| <= u_max, as Python's max(-u_max, min(u_max, u)) evaluates it (a NaN u
   gives u_max, like there); u_max = 0 means no limit. */
static double saturate(double u, double u_max)
{
    double low;
    if (u_max > 0.0) {
        low = u < u_max ? u : u_max;
        return low > -u_max ? low : -u_max;
    }
    return u;
}

/* -- fxsmc.observer.Observer ------------------------------------------------------------------ */
static int make_observer(FxObserver *o, double alpha, double beta, double sigma, double k3,
                         double b, char *msg, size_t size)
{
    int pe = PY_OK;
    memset(o, 0, sizeof *o);            /* reset(): t None, E = E_hat = E_dot = f = d_hat = 0 */
    o->alpha = alpha;
    o->beta = beta;
    o->b = b;
    return make_phi(&o->phi, sigma, k3, &pe, msg, size);
}

/* Observer.update: advance to the sample at time t; u_applied is the u the plant
   integrated since the last sample. Explicit Euler for xi (3.19), the backward difference
   for E' ((3.21) printed forward, paper-notes 2), E_hat by (3.22). Returns 0 or -1. */
static int observer_update(FxObserver *o, double t, double x2, double f, double u_applied,
                           int *pe, char *msg, size_t size)
{
    double E, h, E_tilde, xi, E_hat_gain;
    char a[32], b[32];
    if (!o->started) {
        o->xi = x2;                     /* xi0 = None: the first x2, so E(0) = 0 */
        E = x2 - o->xi;
        o->E_dot = 0.0;
    } else {
        h = t - o->t;
        if (!(h > 0.0)) {
            fx_py_repr(a, sizeof a, o->t);
            fx_py_repr(b, sizeof b, t);
            append(msg, size, "observer: time must increase (from %s to %s)", a, b);
            return -1;
        }
        E_tilde = o->E - o->E_hat;
        xi = o->xi + h * (o->f + o->b * u_applied + o->alpha * o->E);      /* (3.19) */
        o->xi = xi;
        E = x2 - o->xi;
        o->E_dot = (E - o->E) / h;                                        /* (3.21), backward */
        E_hat_gain = (E - o->E) + h * o->beta * phi_odd(&o->phi, E_tilde, pe);   /* (3.22) */
        if (*pe != PY_OK) {
            append(msg, size, "%s", py_error_text(*pe));
            return -1;
        }
        o->E_hat = o->E_hat + E_hat_gain;
    }
    o->started = 1;
    o->t = t;
    o->E = E;
    o->f = f;
    o->d_hat = o->alpha * o->E_hat + o->E_dot;                            /* (3.20) */
    return 0;
}

/* -- parameters ------------------------------------------------------------------------------- */
/* Range.contains. */
static int range_contains(const FxRange *r, double x)
{
    if (!isfinite(x)) return 0;
    if (r->nonzero && x == 0.0) return 0;
    if (r->has_low && (x < r->low || (r->low_open && x == r->low))) return 0;
    if (r->has_high && (x > r->high || (r->high_open && x == r->high))) return 0;
    return 1;
}

/* Face.table_values: every controller and observer row against its valid range; all
   problems in one message, in table order. */
static int check_parameters(const FxModel *m, char *msg, size_t size)
{
    unsigned vr;
    int bad = 0;
    char value[40];
    for (vr = 0; vr < FX_N_VARIABLES; vr++) {
        const FxVariable *var = &fx_variables[vr];
        if (var->causality != FX_PARAMETER)
            continue;
        if (var->type == FX_REAL && !range_contains(&var->range, m->v[vr]))
            fx_py_repr(value, sizeof value, m->v[vr]);
        else if (var->type == FX_ENUMERATION && controller_index(m->v[vr]) < 0)
            snprintf(value, sizeof value, "%d", (int)m->v[vr]);
        else
            continue;                   /* valid; Booleans always are */
        append(msg, size, "%s%s = %s: must be %s", bad ? "; " : "invalid parameter: ",
               var->name, value, var->valid);
        bad = 1;
    }
    return bad ? -1 : 0;
}

/* SampledController.retune: new law gains; the observer keeps its state. */
static int retune(FxModel *m, char *msg, size_t size)
{
    if (make_law(m, msg, size))
        return -1;
    m->b = m->v[VR_input_gain];
    m->u_max = m->v[VR_u_max];
    return 0;
}

/* -- the FMU's model -------------------------------------------------------------------------- */
void fx_model_reset(FxModel *m)
{
    unsigned vr;
    memset(m, 0, sizeof *m);            /* also the padding, so that FMU states compare */
    for (vr = 0; vr < FX_N_VARIABLES; vr++) {
        const FxVariable *var = &fx_variables[vr];
        if (var->type == FX_REAL || var->type == FX_ENUMERATION)
            m->v[vr] = var->start;
        else if (var->type == FX_BOOLEAN && vr == VR_observer)
            m->observer = var->start != 0.0;
    }
}

void fx_model_set_boolean(FxModel *m, unsigned vr, int value)
{
    if (vr == VR_observer)
        m->observer = value != 0;
}

/* FixedTimeSMC.exit_initialization_mode: table_values, then SampledController(values). */
int fx_model_initialize(FxModel *m, char *msg, size_t size)
{
    const double *v = m->v;
    if (check_parameters(m, msg, size))
        return -1;
    if (retune(m, msg, size))
        return -1;
    m->has_observer = m->observer;
    if (m->has_observer
        && make_observer(&m->obs, v[VR_alpha], v[VR_beta], v[VR_observer_sigma],
                         v[VR_observer_k3], m->b, msg, size))
        return -1;
    m->u_last = 0.0;
    m->u_applied_connected = 0;
    m->retune_pending = 0;
    m->initialized = 1;
    return 0;
}

static const unsigned inputs[] = {VR_q, VR_qd, VR_q_ref, VR_qd_ref, VR_qdd_ref, VR_f,
                                  VR_u_applied};

/* FixedTimeSMC.do_step and SampledController.step. */
int fx_model_step(FxModel *m, double t, char *msg, size_t size)
{
    double *v = m->v;
    double u_applied, d_hat, e1, e2, u, S = 0.0;
    int pe = PY_OK;
    unsigned i;
    char num[32];
    if (m->retune_pending) {
        if (check_parameters(m, msg, size) || retune(m, msg, size))
            return -1;
        m->retune_pending = 0;
    }
    for (i = 0; i < sizeof inputs / sizeof inputs[0]; i++) {     /* check_inputs */
        if (!isfinite(v[inputs[i]])) {
            fx_py_repr(num, sizeof num, v[inputs[i]]);
            append(msg, size, "input %s = %s at t = %g: must be finite",
                   fx_variables[inputs[i]].name, num, t);
            return -1;
        }
    }
    /* u_applied = None: what this controller commanded last (right for a Gauss-Seidel
       master whose plant applies the controller's u with no limit). */
    u_applied = m->u_applied_connected ? v[VR_u_applied] : m->u_last;
    d_hat = 0.0;
    if (m->has_observer) {
        if (observer_update(&m->obs, t, v[VR_qd], v[VR_f], u_applied, &pe, msg, size))
            return -1;
        d_hat = m->obs.d_hat;
    }
    e1 = v[VR_q] - v[VR_q_ref];
    e2 = v[VR_qd] - v[VR_qd_ref];
    u = law_eval(&m->law, e1, e2, v[VR_qdd_ref], v[VR_f], m->b, d_hat, &S, &pe);
    if (pe != PY_OK) {
        append(msg, size, "%s", py_error_text(pe));
        return -1;
    }
    u = saturate(u, m->u_max);
    if (!isfinite(u)) {
        fx_py_repr(num, sizeof num, u);
        append(msg, size, "u = %s at t = %g: the control law overflowed", num, t);
        return -1;
    }
    m->u_last = u;
    v[VR_u] = u;
    v[VR_S] = S;
    v[VR_e1] = e1;
    v[VR_e2] = e2;
    v[VR_d_hat] = d_hat;
    return 0;
}

int fx_model_valid(const FxModel *m)
{
    if (m->initialized && (m->law.kind < 0 || m->law.kind >= FX_N_CONTROLLERS))
        return 0;
    return 1;
}
