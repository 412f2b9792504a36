# The M of m_line carrying the 0.9 kg pint, its beer kept from spilling: the liquid's surface may
# tilt at most 10 deg against the glass (issue 12). Unlimited, toppra tilts it 20.7 deg.
name: m_pint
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
  container_axis: [0, 0, 1]        # the glass's axis: the tool z-axis, upright at pitch 0
limits:
  liquid_tilt: 0.17453292519943295  # rad = 10 deg
payload: 0.9
expected:
  status: feasible
  max_duration: 3.6925  # [s] today's best 3.6887 s + 0.1 %
