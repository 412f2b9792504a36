# m_line under torque bounds that are active yet feasible: the shoulder (joint 2) needs up to
# 31.7 N m just to hold the arm and the pint along this M, and 39.7 N m on toppra's
# velocity/acceleration-only trajectory; a 33 N m bound makes toppra slow down by about 8%.
name: m_line_torque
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
limits:
  torque: [10, 33, 15, 5, 5]   # N m per joint
payload: 0.9
expected:
  status: feasible
  max_duration: 3.3819  # [s] today's best 3.3785 s + 0.1 %
