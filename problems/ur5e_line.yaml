# A UR5e carries a 3 kg payload along two straight lines with only its tool axis held straight down
# (the rotation about it free: 5-D IK), resting at the corner. UR's torque limits
# (150/150/150/28/28/28 N m) do not bind at these speeds; the 54 N m shoulder bound here does: the
# shoulder needs up to 48.8 N m just to hold the arm and the payload out (the elbow 34.7 N m), and
# toppra takes about 4 % longer than under the kinematic limits alone.
name: ur5e_line
robot: ur5e
task:
  kind: line
  waypoints:
    - [-0.5, -0.15, 0.35]
    - [-0.5, 0.35, 0.35]
    - [-0.3, 0.35, 0.55]
  tool_axis: [0.0, 0.0, -1.0]
  stop_at_waypoints: true
payload: 3.0
limits:
  torque: [150, 54, 40, 28, 28, 28]   # N m per joint
planners: [lspb, cubic, toppra, topp_jerk, ruckig]
expected:
  status: feasible
  max_duration: 1.9933  # [s] today's best 1.9912 s + 0.1 %
