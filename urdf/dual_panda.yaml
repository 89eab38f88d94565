# Two Franka Panda arms (example-robot-data's panda.urdf, found by its package:// URL) holding
# one box from above: composed in this file alone, no URDF written for it.
# Geometry [m, rad]: the left arm's base at (-0.55, 0, 0), the right one's at (0.55, 0, 0)
# turned by pi about z: the arms face each other along x. The box (0.3 x 0.2 x 0.15, 2.0 kg,
# dual_panda_box.urdf) sits on a floating joint; each hand's tool centre point (panda_hand_tcp,
# z the approach axis) is welded (frame loop) to a grasp frame on the box's top face at
# x = -+0.1, z pointing down into the box. The right grasp is the left one turned by pi about
# the box's z: at the seed (box centre (0, 0, 0.375), level, yaw 0; each arm in Franka's
# "ready" posture family, computed by Newton IK) the mechanism is symmetric under a half turn
# about the world z axis and the two arms' joint values are equal.
# Locked (removed with Pinocchio's reduced model): each arm's joint 3 (a Panda has 7 joints;
# the task has 6 coordinates, so a free joint 3 would leave a self-motion) and the fingers
# (panda_finger_joint2 mimics joint1: pkmtorque couples no joints).
# Mobility (measured by pkmtorque): 18 velocities (6 box + 2 x 6 arm), 12 loop equations ->
# mobility 6, idle 0, dof 6, redundancy 6. Gravity is ignored: j maps the joint torques to the
# external wrench on the box (w = j @ tau), about the box centre, world axes.
name: Dual Panda holding a box
urdf:
  - file: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    prefix: l_
    xyz: [-0.55, 0.0, 0.0]
  - file: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    prefix: r_
    xyz: [0.55, 0.0, 0.0]
    rpy: [0.0, 0.0, 3.141592653589793]
  - file: dual_panda_box.urdf     # no prefix: its names (box, box_joint) are unique already
locked:
  l_panda_joint3: 0.0
  r_panda_joint3: 0.0
  l_panda_finger_joint1: 0.0
  l_panda_finger_joint2: 0.0
  r_panda_finger_joint1: 0.0
  r_panda_finger_joint2: 0.0
frames:
  - {name: left_grasp, parent: box, xyz: [-0.1, 0.0, 0.075], rpy: [3.141592653589793, 0.0, 0.0]}
  - {name: right_grasp, parent: box, xyz: [0.1, 0.0, 0.075], rpy: [3.141592653589793, 0.0, 3.141592653589793]}
loops:
  - {name: left_weld, type: frame, frames: [left_grasp, l_panda_hand_tcp]}
  - {name: right_weld, type: frame, frames: [right_grasp, r_panda_hand_tcp]}
actuated:   # the joint torques [N·m], left arm first
  - l_panda_joint1
  - l_panda_joint2
  - l_panda_joint4
  - l_panda_joint5
  - l_panda_joint6
  - l_panda_joint7
  - r_panda_joint1
  - r_panda_joint2
  - r_panda_joint4
  - r_panda_joint5
  - r_panda_joint6
  - r_panda_joint7
limits:     # the Panda's rated joint torques [N·m] (its URDF's effort limits)
  {l_panda_joint1: 87, l_panda_joint2: 87, l_panda_joint4: 87, l_panda_joint5: 12,
   l_panda_joint6: 12, l_panda_joint7: 12, r_panda_joint1: 87, r_panda_joint2: 87,
   r_panda_joint4: 87, r_panda_joint5: 12, r_panda_joint6: 12, r_panda_joint7: 12}
end_effector:
  frame: box
  task: [x, y, z, rx, ry, rz]   # wrench rows fx fy fz [N], mx my mz [N·m] at the box centre
seed:
  box_joint: [0.0, 0.0, 0.375, 0.0, 0.0, 0.0]   # x y z roll pitch yaw
  l_panda_joint1: 0.0
  l_panda_joint2: -0.349687437856501
  l_panda_joint4: -2.126357636056848
  l_panda_joint5: 0.0
  l_panda_joint6: 1.7766701982003468
  l_panda_joint7: 0.7853981633974476
  r_panda_joint1: 0.0
  r_panda_joint2: -0.349687437856501
  r_panda_joint4: -2.126357636056848
  r_panda_joint5: 0.0
  r_panda_joint6: 1.7766701982003468
  r_panda_joint7: 0.7853981633974476
study:
  circle: [0.0, 0.0, 0.03]      # centre x, y and radius [m] at the seed height and attitude
  samples: 72
  wrench: [0.0, 0.0, -20.0, 0.0, 0.0, 0.0]   # a 2 kg load hanging from the box centre [N]
