/* arm.c: see arm.h. Each function names the Python it ports (fxsmc.arm.plant). */
#include "arm.h"

#include <math.h>

void fx_arm_applied(const FxArm *a, double tau1, double tau2, double applied[2])
{
    applied[0] = fx_limit(tau1, a->tau1_max);
    applied[1] = fx_limit(tau2, a->tau2_max);
}

/* rk4's acc: the acceleration with tau + d(s), d of the pieces in force. */
static void acc(const FxArm *a, const int piece[2], double tau1, double tau2, double s,
                double x1, double x2, double v1, double v2, double qdd[2])
{
    fx_arm_acceleration(&a->p, x1, x2, v1, v2,
                        tau1 + fx_disturbance_piece_value(&a->d1, piece[0], s),
                        tau2 + fx_disturbance_piece_value(&a->d2, piece[1], s), qdd);
}

/* rk4: one classical RK4 step. */
static void rk4(const FxArm *a, const int piece[2], double x[4], double t, double dt,
                double tau1, double tau2)
{
    double q1 = x[0], q2 = x[1], qd1 = x[2], qd2 = x[3], h2 = 0.5 * dt;
    double k1[2], k2[2], k3[2], k4[2], v21, v22, v31, v32, v41, v42;
    acc(a, piece, tau1, tau2, t, q1, q2, qd1, qd2, k1);
    v21 = qd1 + h2 * k1[0];
    v22 = qd2 + h2 * k1[1];
    acc(a, piece, tau1, tau2, t + h2, q1 + h2 * qd1, q2 + h2 * qd2, v21, v22, k2);
    v31 = qd1 + h2 * k2[0];
    v32 = qd2 + h2 * k2[1];
    acc(a, piece, tau1, tau2, t + h2, q1 + h2 * v21, q2 + h2 * v22, v31, v32, k3);
    v41 = qd1 + dt * k3[0];
    v42 = qd2 + dt * k3[1];
    acc(a, piece, tau1, tau2, t + dt, q1 + dt * v31, q2 + dt * v32, v41, v42, k4);
    x[0] = q1 + dt / 6.0 * (qd1 + 2.0 * v21 + 2.0 * v31 + v41);
    x[1] = q2 + dt / 6.0 * (qd2 + 2.0 * v22 + 2.0 * v32 + v42);
    x[2] = qd1 + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
    x[3] = qd2 + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
}

/* TwoLinkArm.jumps: sorted(set(d1.jumps) | set(d2.jumps)) into j (room for both). */
static int jumps(const FxArm *a, double *j)
{
    const double *j1, *j2;
    int n1 = fx_disturbance_jumps(&a->d1, &j1), n2 = fx_disturbance_jumps(&a->d2, &j2);
    int n = 0, i1 = 0, i2 = 0;
    while (i1 < n1 || i2 < n2) {
        double next = i2 >= n2 || (i1 < n1 && j1[i1] <= j2[i2]) ? j1[i1] : j2[i2];
        if (n == 0 || j[n - 1] != next)
            j[n++] = next;
        if (i1 < n1 && j1[i1] == next)
            i1++;
        if (i2 < n2 && j2[i2] == next)
            i2++;
    }
    return n;
}

void fx_arm_advance(const FxArm *a, double x[4], double t, double h, double tau1,
                    double tau2)
{
    double end = t + h, eps, all[4], cuts[5], s, c, mid, dt, k_real;
    int n_cuts = 0, n = jumps(a, all), j, piece[2];
    long k, i;
    /* As Manipulator.advance: no step of ~1e-16 s at a jump on a communication point. */
    eps = fx_margin(end);
    for (j = 0; j < n; j++)
        if (t + eps < all[j] && all[j] < end - eps)
            cuts[n_cuts++] = all[j];
    cuts[n_cuts++] = end;
    s = t;
    for (j = 0; j < n_cuts; j++) {
        c = cuts[j];
        mid = 0.5 * (s + c);
        piece[0] = fx_disturbance_piece(&a->d1, mid);
        piece[1] = fx_disturbance_piece(&a->d2, mid);
        /* max(1, math.ceil((c - a) / max_step - 1e-9)) */
        k_real = ceil((c - s) / a->max_step - 1e-9);
        k = k_real > 1.0 ? (long)k_real : 1;
        dt = (c - s) / (double)k;
        for (i = 0; i < k; i++)
            rk4(a, piece, x, s + (double)i * dt, dt, tau1, tau2);
        s = c;
    }
}

void fx_arm_measure(FxSensor *s, const double x[4], double y[4])
{
    fx_sensor_measure(s, x[0], x[2], &y[0], &y[2]);
    fx_sensor_measure(s, x[1], x[3], &y[1], &y[3]);
}
