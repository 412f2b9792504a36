# Two separate pillars across a longer m-line (x = 0.75 m, 0.45 m high, y from -0.55 to 0.55 m;
# m1 and m2 0.96 m from the shoulder): Bug2 makes two detours, leaving the first pillar's
# boundary before it meets the second. Both pillars sit slightly off the m-line (one beyond it,
# one nearer the base), so the hit and leave points are not symmetric. Turning left keeps the
# arm on the base side of both (forearm about 14 mm from pillar 1 at its leave point).
name: bug2_two_pillars
robot: lynxmotion
task:
  kind: bug2
  waypoints:
    - [0.75, -0.55, 0.45]  # m1
    - [0.75, 0.55, 0.45]   # m2
  tool_pitch: 0.0
  clearance: 0.05
  turn: auto
  sensing_range: 0.15
obstacles:
  - cylinder: {center: [0.77, -0.25], radius: 0.07}
  - cylinder: {center: [0.76, 0.22], radius: 0.06}
expected:
  status: feasible
  max_duration: 3.1424  # [s] today's best 3.1392 s + 0.1 %
