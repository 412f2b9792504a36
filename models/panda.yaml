# Franka Emika Panda, 7 joints, from its URDF. Units: m, kg, rad, s, N m.
# URDF: models/urdf/panda/panda.urdf, copied unchanged from example-robot-data 6.0.0
# (panda_description, upstream franka_ros/franka_description, Apache-2.0: models/urdf/panda/LICENSE;
# example-robot-data's own BSD licence: LICENSE.example-robot-data). Its kinematics and inertials are
# the URDF's; its meshes are not shipped (not needed: loading reads no mesh).
name: panda
kind: serial
urdf: urdf/panda/panda.urdf
base_link: panda_link0
# The flange. The hand (panda_hand, fixed to the flange) and its fingers (locked below) are merged
# into link 7's body, so they count in the dynamics.
tool_link: panda_link8
# The tool frame is the hand's TCP between the fingertips (the URDF's panda_hand_tcp): the hand is
# turned -45 deg about the flange axis and the TCP lies 0.1034 m out along it.
tool: {xyz: [0.0, 0.0, 0.1034], rpy: [0.0, 0.0, -0.7853981633974483]}
locked_joints: {panda_finger_joint1: 0.0}   # fingers closed; panda_finger_joint2 mimics joint1
# Franka's "ready" posture (franka_ros, franka_control's default start), our default IK seed.
home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
# Position, velocity and torque limits come from the URDF's <limit> (they equal Franka's published
# values below). Acceleration and jerk per joint from Franka's documentation, "Robot and interface
# specifications" (Franka Control Interface docs, limits for Panda):
#   q_max   [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973] rad (q_min the negatives, except
#           joint 4: -3.0718 and joint 6: -0.0175)
#   dq_max  [2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100] rad/s
#   ddq_max [15, 7.5, 10, 12.5, 15, 20, 20] rad/s^2
#   dddq_max [7500, 3750, 5000, 6250, 7500, 10000, 10000] rad/s^3
#   tau_max [87, 87, 87, 87, 12, 12, 12] N m
limits:
  acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
  jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
payload: 0.0
gravity: [0.0, 0.0, -9.81]
# Capsule radii per link (m, clearance checks; our assumption from the link castings, about half
# their width): shoulder column, upper arm, elbow, forearm, wrist, and the hand out to the TCP.
radius: [0.08, 0.07, 0.07, 0.065, 0.06, 0.06, 0.05]
