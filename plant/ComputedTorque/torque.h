/* torque.h: the computed-torque law of the two-link arm in C99, physics only (no FMI):
   tau = M^(q) v + C^(q, q') q' + G^(q) + B^ q' with nominal links, and what the arm applied
   in acceleration units, v + M^(q)^-1 (tau_applied - tau). A port of fxsmc.arm.torque with
   the same floating-point operations in the same order, over the arm's dynamics
   (plant/TwoLinkArm/dynamics.c). */
#ifndef FXSMC_TORQUE_H
#define FXSMC_TORQUE_H

#include "dynamics.h"

/* ComputedTorque.tau */
void fx_torque_tau(const FxLinks *p, double v1, double v2, double q1, double q2, double qd1,
                   double qd2, double tau[2]);
/* ComputedTorque.v_applied */
void fx_torque_v_applied(const FxLinks *p, double v1, double v2, double q2, double tau1,
                         double tau2, double tau1_applied, double tau2_applied,
                         double v_applied[2]);

#endif
