/* dynamics.c: see dynamics.h. Each function names the Python it ports (fxsmc.arm.dynamics). */
#include "dynamics.h"

#include <math.h>

/* libm as CPython calls it (math.sin, math.cos): see fmu_src/controller/model.c. */
static double (*volatile const libm_sin)(double) = sin;
static double (*volatile const libm_cos)(double) = cos;

/* M */
void fx_arm_M(const FxLinks *p, double q2, double m[3])
{
    double c2 = libm_cos(q2);
    m[2] = p->m2 * (p->lc2 * p->lc2) + p->I2;
    m[1] = p->m2 * (p->lc2 * p->lc2 + p->l1 * p->lc2 * c2) + p->I2;
    m[0] = p->m1 * (p->lc1 * p->lc1) + p->m2 * (p->l1 * p->l1 + p->lc2 * p->lc2
                                                + 2.0 * p->l1 * p->lc2 * c2) + p->I1 + p->I2;
}

/* h, C and C_qd: C = [[h q2', h (q1' + q2')], [-h q1', 0]]. */
void fx_arm_C_qd(const FxLinks *p, double q2, double qd1, double qd2, double c[2])
{
    double k = -p->m2 * p->l1 * p->lc2 * libm_sin(q2);
    double c11 = k * qd2, c12 = k * (qd1 + qd2), c21 = -k * qd1;
    c[0] = c11 * qd1 + c12 * qd2;
    c[1] = c21 * qd1;
}

/* G */
void fx_arm_G(const FxLinks *p, double q1, double q2, double g[2])
{
    double g12 = p->m2 * p->lc2 * p->g * libm_cos(q1 + q2);
    g[0] = (p->m1 * p->lc1 + p->m2 * p->l1) * p->g * libm_cos(q1) + g12;
    g[1] = g12;
}

/* B_qd */
void fx_arm_B_qd(const FxLinks *p, double qd1, double qd2, double f[2])
{
    f[0] = p->b1 * qd1;
    f[1] = p->b2 * qd2;
}

/* solve */
void fx_arm_solve(const double m[3], double x1, double x2, double y[2])
{
    double det = m[0] * m[2] - m[1] * m[1];
    y[0] = (m[2] * x1 - m[1] * x2) / det;
    y[1] = (m[0] * x2 - m[1] * x1) / det;
}

/* acceleration */
void fx_arm_acceleration(const FxLinks *p, double q1, double q2, double qd1, double qd2,
                         double tau1, double tau2, double qdd[2])
{
    double m[3], c[2], g[2], f[2];
    fx_arm_C_qd(p, q2, qd1, qd2, c);
    fx_arm_G(p, q1, q2, g);
    fx_arm_B_qd(p, qd1, qd2, f);
    fx_arm_M(p, q2, m);
    fx_arm_solve(m, tau1 - c[0] - g[0] - f[0], tau2 - c[1] - g[1] - f[1], qdd);
}
