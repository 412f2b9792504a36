# Lynxmotion 5-DoF arm of the seed report (shared/seed, §1-§2, §6), as corrected in SEED_NOTES.md.
# Units: m, kg, kg m^2, rad, s. Every number says where it comes from.
name: lynxmotion
kind: serial
# Proximal (modified, Craig) DH, one row per joint: [alpha_{i-1}, a_{i-1}, d_i, theta_offset_i].
# Seed Table 1: d1 = 0.2, L1 = L2 = 0.5, L3 = 0.2 (L3 runs along y4, frame 5 at its end).
dh:
  - [0.0, 0.0, 0.2, 0.0]          # joint 1, base yaw: d1 = 0.2 (Table 1)
  - [1.5707963267948966, 0.0, 0.0, 0.0]   # joint 2, shoulder: alpha_1 = pi/2 (Table 1)
  - [0.0, 0.5, 0.0, 0.0]          # joint 3, elbow: a_2 = L1 = 0.5 (Table 1)
  - [0.0, 0.5, 0.0, 0.0]          # joint 4, wrist pitch: a_3 = L2 = 0.5 (Table 1)
  - [-1.5707963267948966, 0.0, 0.2, 0.0]  # joint 5, wrist roll: alpha_4 = -pi/2, d5 = L3 = 0.2 (Table 1)
tool: [0.0, 0.0, 0.0]             # tool point in frame 5: its origin (seed §1, eq. 2-5)
limits:
  # theta1, theta5 in [-pi, pi]; theta2..4 in [-150 deg, 150 deg] (issue 2; the seed's +-90 deg
  # of §2 is only its workspace plot's range, reproducible with `planner workspace --seed-ranges`).
  position_lower: [-3.141592653589793, -2.6179938779914944, -2.6179938779914944, -2.6179938779914944, -3.141592653589793]
  position_upper: [3.141592653589793, 2.6179938779914944, 2.6179938779914944, 2.6179938779914944, 3.141592653589793]
  velocity: 2.0                   # rad/s on every joint (seed Table 2)
  acceleration: 7.0               # rad/s^2 on every joint (seed Table 2)
  jerk: 50.0                      # rad/s^3: our assumption, the seed gives no jerk limit
seed_ranges:                      # seed §2 workspace plot ranges (theta2..4 in [-pi/2, pi/2])
  lower: [-3.141592653589793, -1.5707963267948966, -1.5707963267948966, -1.5707963267948966, -3.141592653589793]
  upper: [3.141592653589793, 1.5707963267948966, 1.5707963267948966, 1.5707963267948966, 3.141592653589793]
# Capsule radii (m, clearance checks, our assumption): 0.04 base column, 0.03 upper arm and forearm,
# 0.015 wrist link, so that Bug2's default 0.02 m tool clearance also keeps the wrist off a pillar.
# Inertial parameters per link (link i moves with joint i), fixed in issue 2 from seed Table 2:
# masses 2, 2, 1 kg, centre of mass at mid-link, isotropic inertia about the COM
# 0.5, 0.5, 0.25 kg m^2 (about 12x a uniform rod's, the seed's assumption; SEED_NOTES.md).
links:
  - {mass: 0.0, com: [0.0, 0.0, 0.0], inertia: 0.0, radius: 0.04}     # link 1 (base turret): massless (issue 2)
  - {mass: 2.0, com: [0.25, 0.0, 0.0], inertia: 0.5, radius: 0.03}    # link 2, upper arm L1 along x2
  - {mass: 2.0, com: [0.25, 0.0, 0.0], inertia: 0.5, radius: 0.03}    # link 3, forearm L2 along x3
  - {mass: 1.0, com: [0.0, 0.1, 0.0], inertia: 0.25, radius: 0.015}   # link 4, L3 along y4 (a slim wrist)
  - {mass: 0.0, com: [0.0, 0.0, 0.0], inertia: 0.0, radius: 0.0}      # link 5 (roll): massless (issue 2); the tool point itself, kept off pillars by task.clearance
payload: 0.9                      # kg point mass at the tool point: the pint (seed §6)
gravity: [0.0, 0.0, -9.81]        # m/s^2 in the base frame
# Analytic IK for this geometry (planner/robot/ik_lynxmotion.py): shoulder height d1 and
# the three link lengths L1, L2, L3 above. Other serial models use the numeric IK.
ik: lynxmotion
