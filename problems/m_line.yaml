# The reachable M joined by straight Cartesian lines, resting at each waypoint.
name: m_line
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
  stop_at_waypoints: true
baseline: {segment_time: 2.0}
expected:
  status: feasible
  max_duration: 3.122  # [s] today's best 3.1189 s + 0.1 %
