# The M lines with the three interior corners blended within 1 cm: the arm does not stop there.
name: m_line_blend
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
    - [0.0, 0.55, 0.6]
    - [0.0, 0.8, 0.7]
    - [0.0, 0.3, 0.7]
  tool_pitch: 0.0
  stop_at_waypoints: false
  blend_tolerance: 0.01
expected:
  status: feasible
  max_duration: 3.0232  # [s] today's best 3.0202 s + 0.1 %
