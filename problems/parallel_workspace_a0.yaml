# Seed §5.2, Figure 12: the 3-RRR workspace with the platform unrotated (a = 0) on the seed's
# 25 x 25 grid over the base triangle, with the configuration of Figure 9 (C = B, the centroid).
name: parallel_workspace_a0
robot: rrr3
task:
  kind: parallel_workspace
  orientation: 0.0
  grid: 25
expected:
  status: computed
  min_area_mm2: 64976  # today's 65042 mm^2 - 0.1 %
