# A Franka Panda draws an L of two straight lines 0.2 m above its base plate with the hand pointing
# straight down (tool z-axis along -z, x along +x: roll pi), resting at the corner. Franka's published
# limits (models/panda.yaml: velocity, acceleration, jerk and torque per joint). IK: the full pose along
# both lines, each sample continuing from the previous one; the redundant seventh joint stays near
# the start posture (Franka's "ready" pose, the model's home).
name: panda_line
robot: panda
task:
  kind: line
  waypoints:
    - [0.45, -0.25, 0.35]
    - [0.45, 0.25, 0.35]
    - [0.25, 0.25, 0.35]
  tool_orientation: [3.141592653589793, 0.0, 0.0]   # rad [roll, pitch, yaw]: pointing down
  stop_at_waypoints: true
planners: [lspb, cubic, toppra, topp_jerk, ruckig]
expected:
  status: feasible
  max_duration: 1.191  # [s] today's best 1.1897 s + 0.1 %
