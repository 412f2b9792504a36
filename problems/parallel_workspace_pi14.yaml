# Seed §5.2, Figure 13: the workspace with the platform rotated by a = pi/14, and the
# configuration of Figure 11 (a = pi/14, C = B + (0, 20) mm).
name: parallel_workspace_pi14
robot: rrr3
task:
  kind: parallel_workspace
  orientation: 0.2243994752564138   # pi/14
  grid: 25
  center: [251.14736709748726, 165.0]   # B + (0, 20) mm
expected:
  status: computed
  min_area_mm2: 61536  # today's 61598 mm^2 - 0.1 %
