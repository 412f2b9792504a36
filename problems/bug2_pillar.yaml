# Seed §4.3: serve a pint (tool upright, pitch 0) along the m-line from m1 to m2 past one
# floor-to-ceiling pillar standing across it. The m-line runs in +y at x = 0.7 m, 0.45 m high;
# m1 and m2 are 0.87 m from the shoulder (0, 0, 0.2) (reach 1.20 m; IK checked by bug2_motion).
# The pillar, r = 80 mm, is centred on the m-line. Clearance 50 mm: the tool point keeps 50 mm
# from the pillar surface, 20 mm beyond the 30 mm capsules of the wrist links (models/lynxmotion.yaml).
# Turning left walks round the side nearer the base, which keeps the whole arm clear (forearm
# about 18 mm from the pillar); turning right would put the pillar between base and tool.
# The online planner (ruckig_online) sees the pillar 150 mm ahead and rounds it without stopping.
name: bug2_pillar
robot: lynxmotion
task:
  kind: bug2
  waypoints:
    - [0.7, -0.4, 0.45]   # m1
    - [0.7, 0.4, 0.45]    # m2
  tool_pitch: 0.0
  clearance: 0.05
  turn: auto
  sensing_range: 0.15
obstacles:
  - cylinder: {center: [0.7, 0.0], radius: 0.08}
expected:
  status: feasible
  max_duration: 1.8637  # [s] today's best 1.8618 s + 0.1 %
