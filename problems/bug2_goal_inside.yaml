# The goal lies inside a pillar: m2 = (0.7, 0.4) is 20 mm from the centre of a pillar of
# radius 80 mm (130 mm once the 50 mm clearance is added). The task is invalid: no path can end
# there, and the error says which pillar and by how much.
name: bug2_goal_inside
robot: lynxmotion
task:
  kind: bug2
  waypoints:
    - [0.7, -0.4, 0.45]   # m1
    - [0.7, 0.4, 0.45]    # m2, inside the pillar
  tool_pitch: 0.0
  clearance: 0.05
obstacles:
  - cylinder: {center: [0.7, 0.42], radius: 0.08}
expected:
  status: invalid
  message: "goal (0.7, 0.4) lies inside pillar 0"
