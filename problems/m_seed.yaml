# The seed's M points exactly (§4): point 4, (0, 1, 1.0), is 1.2806 m from the shoulder
# (0, 0, 0.2) but the arm reaches 1.20 m (docs/seed-errata.md), so the task is unreachable.
name: m_seed
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.0, 0.5]
    - [0.0, 1.0, 0.5]
    - [0.0, 0.5, 0.8]
    - [0.0, 1.0, 1.0]
    - [0.0, 0.0, 1.0]
  tool_pitch: 0.0
expected:
  status: unreachable
  message: "point 4 (0, 1, 1) is 1.2806 m from the shoulder (0, 0, 0.2); the reach is 1.20 m"
