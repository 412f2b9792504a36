# The Franka Panda carries an open glass, flange pointing down (issue 12): the hand's z-axis is held
# along -z, so the glass's axis is the tool's -z (container_axis [0, 0, -1]); its liquid may tilt
# 15 deg, the TCP moves at most 1.0 m/s and 5 m/s^2. Two straight lines 0.3 m above the base plate,
# resting at the corner; Franka's published joint limits (models/panda.yaml).
name: panda_glass
robot: panda
task:
  kind: line
  waypoints:
    - [0.5, -0.4, 0.3]
    - [0.5, 0.4, 0.3]
    - [0.3, 0.4, 0.5]
  tool_axis: [0, 0, -1]             # the flange points straight down
  container_axis: [0, 0, -1]        # the glass stands on the hand: up in the world
limits:
  tool_speed: 1.0                   # m/s
  tool_acceleration: 5.0            # m/s^2
  liquid_tilt: 0.2617993877991494   # rad = 15 deg
payload: 0.5                        # kg: the glass and its drink
expected:
  status: feasible
  max_duration: 1.7786  # [s] today's best 1.7768 s + 0.1 %
