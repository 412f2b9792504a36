# The arm's reachable workspace under its joint limits (seed §2, Listing 2, vectorised).
name: workspace_lynxmotion
robot: lynxmotion
task:
  kind: workspace
  samples_per_joint: 15
expected: {status: computed}
