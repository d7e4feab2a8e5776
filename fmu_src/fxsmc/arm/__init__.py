"""The planar two-link arm, the system the controller is dropped into beside FMUs it was
not written for: its dynamics M(q) q'' + C(q, q') q' + G(q) + B q' = tau + d (dynamics), the
arm as a plant with disturbances, actuator limits and measurement noise, integrated by RK4
with tau held (plant), and the computed-torque law that turns each joint's acceleration
command into torques with a nominal model of the arm (torque)."""
