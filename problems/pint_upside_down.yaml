# A container whose axis points down (container_axis -z of the upright tool): its liquid would
# pour out at rest, whatever the speed (issue 12). Expected infeasible, naming where.
name: pint_upside_down
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
  tool_pitch: 0.0
  container_axis: [0, 0, -1]
limits:
  liquid_tilt: 0.17453292519943295  # rad = 10 deg
payload: 0.9
expected: {status: infeasible, message: "at rest the container is already tilted 180.00 deg"}
