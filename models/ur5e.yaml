# Universal Robots UR5e, 6 joints, standard DH. Units: m, kg, kg m^2, rad, s, N m.
# Sources:
#   [DH]  Universal Robots, "DH Parameters for calculations of kinematics and dynamics" (UR support
#         article): the DH table, link masses and centres of mass in the DH link frames.
#   [ROS] Universal_Robots_ROS2_Description, config/ur5e/physical_parameters.yaml (inertia tensors)
#         and config/ur5e/joint_limits.yaml (position, velocity, acceleration, effort limits; it cites
#         the UR5e User Manual and UR's "Max. joint torques" article).
name: ur5e
kind: serial
convention: standard
# Standard DH rows [d_i, theta_offset_i, a_i, alpha_i], frame i = RotZ(theta) TransZ(d) TransX(a) RotX(alpha) [DH].
dh:
  - [0.1625, 0.0, 0.0, 1.5707963267948966]      # joint 1, base:      d1 = 0.1625, alpha1 = pi/2
  - [0.0, 0.0, -0.425, 0.0]                     # joint 2, shoulder:  a2 = -0.425
  - [0.0, 0.0, -0.3922, 0.0]                    # joint 3, elbow:     a3 = -0.3922
  - [0.1333, 0.0, 0.0, 1.5707963267948966]      # joint 4, wrist 1:   d4 = 0.1333, alpha4 = pi/2
  - [0.0997, 0.0, 0.0, -1.5707963267948966]     # joint 5, wrist 2:   d5 = 0.0997, alpha5 = -pi/2
  - [0.0996, 0.0, 0.0, 0.0]                     # joint 6, wrist 3:   d6 = 0.0996 (the tool flange)
tool: [0.0, 0.0, 0.0]             # the flange centre, frame 6's origin
limits:
  # [ROS] joint_limits.yaml: +-360 deg, the elbow +-180 deg (physically it cannot turn further).
  position_lower: [-6.283185307179586, -6.283185307179586, -3.141592653589793, -6.283185307179586, -6.283185307179586, -6.283185307179586]
  position_upper: [6.283185307179586, 6.283185307179586, 3.141592653589793, 6.283185307179586, 6.283185307179586, 6.283185307179586]
  velocity: 3.141592653589793     # 180 deg/s on every joint [ROS], from the UR5e User Manual
  # 180 deg/s^2 on every joint [ROS]: UR publishes no acceleration limit; the ROS description sets this
  # one for MoveIt's time-optimal trajectories. We take it as the limit.
  acceleration: 3.141592653589793
  # UR publishes no jerk limit and the ROS description none either. Our assumption: 10 x the
  # acceleration per second (full acceleration reached in 0.1 s).
  jerk: 31.41592653589793
  torque: [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]   # N m [ROS] max_effort, UR's "Max. joint torques"
# Links: mass and centre of mass in link i's DH frame [DH]. Inertia [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
# about the centre of mass [ROS] physical_parameters.yaml "tensor": there each tensor is given in the
# URDF link frame turned by the file's "rotation" (roll pi/2 on the shoulder and wrist 1, -pi/2 on
# wrist 2), which maps the [ROS] centres of mass onto the [DH] ones: we assume these turned frames are
# UR's DH frames (same axes), so the tensors are used as given. Radii (capsules between successive
# DH frame origins, clearance checks): our assumption from the link tubes' size.
links:
  - {mass: 3.761, com: [0.0, -0.02561, 0.00193], inertia: [0.00700210, 0.00648091, 0.00657286, 0.00000073, -0.00001053, 0.00049994], radius: 0.075}
  - {mass: 8.058, com: [0.2125, 0.0, 0.11336], inertia: [0.01505885, 0.33388086, 0.33247207, -0.00005400, 0.00000563, -0.00000181], radius: 0.06}
  - {mass: 2.846, com: [0.15, 0.0, 0.0265], inertia: [0.00399632, 0.07879254, 0.07848510, -0.00001365, 0.00137272, -0.00000660], radius: 0.05}
  - {mass: 1.37, com: [0.0, -0.0018, 0.01634], inertia: [0.00165491, 0.00135962, 0.00126279, -0.00000282, -0.00000438, 0.00010157], radius: 0.045}
  - {mass: 1.3, com: [0.0, 0.0018, 0.01634], inertia: [0.00135617, 0.00127827, 0.00096614, -0.00000274, 0.00000444, -0.00005048], radius: 0.045}
  - {mass: 0.365, com: [0.0, 0.0, -0.001159], inertia: [0.00018694, 0.00018908, 0.00025756, 0.00000006, -0.00000017, -0.00000092], radius: 0.045}
payload: 0.0                      # kg; a problem sets its own (ur5e_line: 3 kg)
gravity: [0.0, 0.0, -9.81]
# Our default IK seed: shoulder lifted, elbow bent 90 deg, wrist turned so the flange points down
# (away from the stretched-out singular zero posture).
home: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
