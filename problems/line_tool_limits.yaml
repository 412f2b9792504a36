# A straight line under task-space limits only: the tool point at most 0.5 m/s and 2 m/s^2
# (issue 12); unlimited, toppra moves it at up to 1.04 m/s and 5.36 m/s^2.
name: line_tool_limits
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
    - [0.0, 0.8, 0.7]
  tool_pitch: 0.0
limits:
  tool_speed: 0.5          # m/s
  tool_acceleration: 2.0   # m/s^2
expected:
  status: feasible
  max_duration: 2.0046  # [s] today's best 2.0026 s + 0.1 %
