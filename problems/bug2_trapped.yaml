# The goal is enclosed: six pillars (r = 60 mm) on a circle of 120 mm round m2 overlap once
# inflated by the 50 mm clearance (centres 120 mm apart, inflated radii 110 mm), leaving m2
# itself free (120 mm from each centre). Bug2's boundary walk round the ring returns to its
# hit point without a leave point on the m-line: the goal is unreachable whichever way it turns.
name: bug2_trapped
robot: lynxmotion
task:
  kind: bug2
  waypoints:
    - [0.7, -0.4, 0.45]   # m1
    - [0.7, 0.4, 0.45]    # m2, in the middle of the ring
  tool_pitch: 0.0
  clearance: 0.05
  sensing_range: 0.15
obstacles:   # centres (0.7, 0.4) + 0.12 (cos a, sin a), a = 0, 60, ..., 300 deg
  - cylinder: {center: [0.82, 0.4], radius: 0.06}
  - cylinder: {center: [0.76, 0.503923], radius: 0.06}
  - cylinder: {center: [0.64, 0.503923], radius: 0.06}
  - cylinder: {center: [0.58, 0.4], radius: 0.06}
  - cylinder: {center: [0.64, 0.296077], radius: 0.06}
  - cylinder: {center: [0.76, 0.296077], radius: 0.06}
expected:
  status: unreachable
  message: "goal (0.7, 0.4) is unreachable from start (0.7, -0.4)"
