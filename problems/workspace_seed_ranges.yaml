# The seed's Figure 2: theta2..4 sampled over its plot range [-pi/2, pi/2].
name: workspace_seed_ranges
robot: lynxmotion
task:
  kind: workspace
  seed_ranges: true
  samples_per_joint: 15
expected: {status: computed}
