# Seed §5.1, Figure 10: the configuration at a = pi/18 with C = B (and its workspace).
name: parallel_config_pi18
robot: rrr3
task:
  kind: parallel_workspace
  orientation: 0.17453292519943295  # pi/18
  grid: 25
expected:
  status: computed
  min_area_mm2: 63447  # today's 63511 mm^2 - 0.1 %
