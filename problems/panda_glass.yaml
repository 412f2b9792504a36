# The Franka Panda carries an open glass, flange pointing down (issue 12): the glass's axis is the
# tool's -z (container_axis [0, 0, -1]), its liquid may tilt 15 deg, the TCP moves at most 1.0 m/s
# and 5 m/s^2. Joint moves that keep -q2 + q4 + q6 and q3 = q5 = 0 (the arm's pitch chain) keep
# the flange pointing straight down along every joint line: from Franka's "ready" posture swing
# out to the left, then across to the right.
name: panda_glass
robot: panda
task:
  kind: free
  joint_waypoints:
    - [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    - [1.2, -0.385, 0.0, -1.956, 0.0, 1.571, 0.785]
    - [-0.9, -0.985, 0.0, -2.556, 0.0, 1.571, 0.785]
  container_axis: [0, 0, -1]
limits:
  tool_speed: 1.0                   # m/s
  tool_acceleration: 5.0            # m/s^2
  liquid_tilt: 0.2617993877991494   # rad = 15 deg
payload: 0.5                        # kg: the glass and its drink
expected:
  status: feasible
  max_duration: 2.1306  # [s] today's best 2.1284 s + 0.1 %
