# The fixed-turn rule would sweep the arm into the pillar. The m-line runs in -y at x = 0.55 m
# (m1 and m2 0.80 m from the shoulder); the pillar (r = 100 mm) stands on it, a little beyond.
# Bug2's usual left turn walks round the far side of the pillar: there the tool is behind the
# pillar as seen from the base and the forearm (link 3) would pass about 130 mm inside it. The
# Bug2 motion checks the whole arm (capsules of every link against every pillar) for both turns,
# takes the right turn round the base side (forearm about 20 mm clear) and says so in its notes.
name: bug2_arm_side
robot: lynxmotion
task:
  kind: bug2
  waypoints:
    - [0.55, 0.45, 0.45]   # m1
    - [0.55, -0.45, 0.45]  # m2
  tool_pitch: 0.0
  clearance: 0.05
  turn: auto
  sensing_range: 0.15
obstacles:
  - cylinder: {center: [0.58, 0.0], radius: 0.1}
expected:
  status: feasible
  max_duration: 1.9317  # [s] today's best 1.9297 s + 0.1 %
  message: "turn left: forearm (link 3) would pass"
