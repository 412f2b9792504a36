# The reachable M: the seed's shape at half scale, free motion (joint-space lines), tool pitch 0
# (pint upright), resting at each waypoint as in the seed.
name: m_free
robot: lynxmotion
task:
  kind: free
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
  max_duration: 3.0573  # [s] today's best 3.0542 s + 0.1 %
