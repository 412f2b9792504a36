# m_pint judged for jerk: the pint's 10 deg liquid tilt and the arm's 50 rad/s^3 jerk limit
# together (issue 12); topp_jerk holds both, the ruckig planner meets the tilt by slowing down.
name: m_pint_jerk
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
  container_axis: [0, 0, 1]
limits:
  jerk: 50.0                        # rad/s^3 on every joint (the model's)
  liquid_tilt: 0.17453292519943295  # rad = 10 deg
payload: 0.9
planners: [ruckig, topp_jerk]
expected:
  status: feasible
  max_duration: 4.3575  # [s] today's best 4.3531 s + 0.1 %
