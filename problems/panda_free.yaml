# A Franka Panda moves between three Cartesian poses in joint space (free motion, resting at each):
# IK of the full pose at each waypoint (hand pointing down, then tilted), seeded by the previous one;
# joint lines between them under Franka's per-joint limits (velocity, acceleration, jerk, torque). Where
# Ruckig cannot phase-synchronise a joint line under them, ``ruckig`` follows it as a 1-DoF motion.
name: panda_free
robot: panda
task:
  kind: free
  waypoints:
    - [0.45, -0.3, 0.4, 3.141592653589793, 0.0, 0.0]
    - [0.35, 0.35, 0.55, 2.6, 0.3, 0.8]
    - [0.6, 0.0, 0.25, 3.141592653589793, 0.0, 1.5707963267948966]
expected:
  status: feasible
  max_duration: 1.3856  # [s] today's best 1.3842 s + 0.1 %
