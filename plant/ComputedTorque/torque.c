/* torque.c: see torque.h. Each function names the Python it ports (fxsmc.arm.torque). */
#include "torque.h"

void fx_torque_tau(const FxLinks *p, double v1, double v2, double q1, double q2, double qd1,
                   double qd2, double tau[2])
{
    double m[3], c[2], g[2], f[2];
    fx_arm_M(p, q2, m);
    fx_arm_C_qd(p, q2, qd1, qd2, c);
    fx_arm_G(p, q1, q2, g);
    fx_arm_B_qd(p, qd1, qd2, f);
    tau[0] = m[0] * v1 + m[1] * v2 + c[0] + g[0] + f[0];
    tau[1] = m[1] * v1 + m[2] * v2 + c[1] + g[1] + f[1];
}

void fx_torque_v_applied(const FxLinks *p, double v1, double v2, double q2, double tau1,
                         double tau2, double tau1_applied, double tau2_applied,
                         double v_applied[2])
{
    double m[3], w[2];
    fx_arm_M(p, q2, m);
    fx_arm_solve(m, tau1_applied - tau1, tau2_applied - tau2, w);
    v_applied[0] = v1 + w[0];
    v_applied[1] = v2 + w[1];
}
