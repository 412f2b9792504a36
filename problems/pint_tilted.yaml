# The pint carried at a tool pitch of 20 deg with a 10 deg liquid tilt limit: the glass is tilted
# past the limit already at rest, so no speed helps (issue 12). Expected infeasible, naming where.
name: pint_tilted
robot: lynxmotion
task:
  kind: line
  waypoints:
    - [0.0, 0.3, 0.45]
    - [0.0, 0.8, 0.45]
  tool_pitch: 0.3490658503988659   # rad = 20 deg
limits:
  liquid_tilt: 0.17453292519943295  # rad = 10 deg
payload: 0.9
expected: {status: infeasible, message: "at rest the container is already tilted 20.00 deg"}
