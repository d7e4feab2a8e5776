/* dynamics.h: the planar two-link arm's dynamics in C99, M(q) q'' + C(q, q') q' + G(q) + B q'
   = tau + d (Spong, Hutchinson & Vidyasagar 2006, section 7.4, with viscous friction), one
   function per term. A port of fxsmc.arm.dynamics with the same floating-point operations
   in the same order, shared by the arm (arm.c) and the computed-torque law
   (plant/ComputedTorque/torque.c). */
#ifndef FXSMC_ARM_DYNAMICS_H
#define FXSMC_ARM_DYNAMICS_H

/* Links: the physical parameters (the arm's, or the computed-torque law's nominal ones). */
typedef struct {
    double m1, m2, l1, l2, lc1, lc2, I1, I2, b1, b2, g;
} FxLinks;

/* M(q) as {M11, M12, M22}; it depends on q2 only. */
void fx_arm_M(const FxLinks *p, double q2, double m[3]);
/* C(q, q') q'. */
void fx_arm_C_qd(const FxLinks *p, double q2, double qd1, double qd2, double c[2]);
/* G(q). */
void fx_arm_G(const FxLinks *p, double q1, double q2, double g[2]);
/* B q'. */
void fx_arm_B_qd(const FxLinks *p, double qd1, double qd2, double f[2]);
/* M^-1 x for m = {M11, M12, M22}. */
void fx_arm_solve(const double m[3], double x1, double x2, double y[2]);
/* q'' = M^-1 (tau - C q' - G - B q') (tau: torques and disturbances together). */
void fx_arm_acceleration(const FxLinks *p, double q1, double q2, double qd1, double qd2,
                         double tau1, double tau2, double qdd[2]);

#endif
