# Planar 3R relaxation of the Lynxmotion arm, seed §6 (Figure 14, Table 2): theta1 fixed,
# the arm's vertical plane as the xy plane, gravity along -y. Units: m, kg, kg m^2.
name: planar3r
kind: serial
dh:                               # modified DH rows [alpha_{i-1}, a_{i-1}, d_i, theta_offset_i]
  - [0.0, 0.0, 0.0, 0.0]          # joint 1 at the origin
  - [0.0, 0.5, 0.0, 0.0]          # joint 2: L1 = 0.5 along x1 (Table 2)
  - [0.0, 0.5, 0.0, 0.0]          # joint 3: L2 = 0.5 along x2 (Table 2)
tool: [0.2, 0.0, 0.0]             # tip: L3 = 0.2 along x3 (Table 2)
limits:
  position_lower: [-3.141592653589793, -2.6179938779914944, -2.6179938779914944]
  position_upper: [3.141592653589793, 2.6179938779914944, 2.6179938779914944]
  velocity: 2.0                   # rad/s (Table 2)
  acceleration: 7.0               # rad/s^2 (Table 2)
  jerk: 50.0                      # rad/s^3: our assumption
links:                            # masses 2, 2, 1 kg, COM mid-link, inertias 0.5, 0.5, 0.25 kg m^2 (Table 2)
  - {mass: 2.0, com: [0.25, 0.0, 0.0], inertia: 0.5, radius: 0.03}
  - {mass: 2.0, com: [0.25, 0.0, 0.0], inertia: 0.5, radius: 0.03}
  - {mass: 1.0, com: [0.1, 0.0, 0.0], inertia: 0.25, radius: 0.03}
payload: 0.9                      # kg at the tip: the pint (seed §6)
gravity: [0.0, -9.81, 0.0]        # m/s^2, -y in the plane (seed Figure 14)
ik: numeric
