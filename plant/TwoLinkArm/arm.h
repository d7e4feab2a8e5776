/* arm.h: the two-link arm as a plant in C99, physics only (no FMI): its dynamics
   (dynamics.h), a disturbance torque per joint and the saturation and measurement noise of
   the single-link plant (plant/Manipulator/manipulator.h, pyrandom.h), RK4 with tau held,
   split at either disturbance's jumps. A port of fxsmc.arm.plant with the same
   floating-point operations in the same order. Plain structs without pointers: an FMU
   state is a copy of them. */
#ifndef FXSMC_ARM_H
#define FXSMC_ARM_H

#include "dynamics.h"
#include "manipulator.h"

typedef struct {
    FxLinks p;
    FxDisturbance d1, d2;
    double max_step;            /* largest internal RK4 step */
    double tau1_max, tau2_max;  /* actuator limits; 0 disables one */
} FxArm;

/* TwoLinkArm.applied: the torques the actuators deliver. */
void fx_arm_applied(const FxArm *a, double tau1, double tau2, double applied[2]);
/* TwoLinkArm.advance: x = {q1, q2, q1', q2'} from t to t + h, tau held. */
void fx_arm_advance(const FxArm *a, double x[4], double t, double h, double tau1,
                    double tau2);
/* measure: y = the measured {q1, q2, q1', q2'}; draws q1, q1', q2, q2'. */
void fx_arm_measure(FxSensor *s, const double x[4], double y[4]);

#endif
