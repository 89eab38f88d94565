<?xml version="1.0"?>
<!-- The box the two Pandas of dual_panda.yaml hold: 0.3 x 0.2 x 0.15 m, 2.0 kg, on a floating
     joint (dual_panda.yaml fixes this file's root link box_base to the world). -->
<robot name="dual_panda_box">
  <link name="box_base"/>
  <link name="box">
    <inertial>
      <mass value="2.0"/>
      <inertia ixx="0.010417" iyy="0.018750" izz="0.021667" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <geometry><box size="0.3 0.2 0.15"/></geometry>
      <material name="box_blue"><color rgba="0.25 0.45 0.8 1.0"/></material>
    </visual>
  </link>
  <joint name="box_joint" type="floating">
    <parent link="box_base"/>
    <child link="box"/>
  </joint>
</robot>
