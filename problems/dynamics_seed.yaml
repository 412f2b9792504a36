# The seed's §6 question: the planar 3R relaxation's torques at the stretched pose q = 0 with the
# 0.9 kg pint, at the assumed 2 rad/s and 7 rad/s^2 on every joint (Table 2), beside the torques the
# seed claims (9.26, 40.28, 82 N m; docs/seed-errata.md: not reproducible, and in an impossible order).
name: dynamics_seed
robot: planar3r
task:
  kind: dynamics
  q: 0.0
  qd: 2.0
  qdd: 7.0
  claimed_torque: [9.26, 40.28, 82.0]
payload: 0.9
expected: {status: computed}
