<?xml version="1.0"?>
<!-- The 2-RRR of Choi, Seo & Lee (Fig. 1 and 3) with its link lengths as xacro arguments: the
     bundled 2rrr.urdf is this file at its defaults (tools/make_planar_urdf.py writes that one).
     Legs A-E-C (l1, l2) and B-F-D (l4, l5), the bar C-D (l3) with the tool link at its middle,
     B at (b, 0) on the base. The loop is cut at D: link bar_end (on the bar) and link
     fore_r_tip (on the right forearm) must coincide. Every link is an aluminium rod of 8 mm
     diameter (cylinder visual, rod inertia). Expand it with `xacro 2rrr.urdf.xacro l1:=0.22`,
     or load 2rrr_param.yaml with `args:`, `pk.load(..., args={"l1": 0.22})` or the command
     line's arg option (NAME=VALUE). -->
<robot name="2rrr" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="l1" default="0.2"/>
  <xacro:arg name="l2" default="0.2"/>
  <xacro:arg name="l3" default="0.15"/>
  <xacro:arg name="l4" default="0.2"/>
  <xacro:arg name="l5" default="0.2"/>
  <xacro:arg name="b" default="0.15"/>

  <xacro:property name="rho" value="2700.0"/>    <!-- [kg/m^3] -->
  <xacro:property name="r" value="0.004"/>       <!-- rod radius [m] -->
  <xacro:property name="limit" value="${2 * pi}"/>

  <xacro:if value="${min(float('$(arg l1)'), float('$(arg l2)'), float('$(arg l3)'), float('$(arg l4)'), float('$(arg l5)')) &lt;= 0}">
    ${xacro.fatal('every link length (l1 to l5) must be positive')}
  </xacro:if>

  <!-- a rod from the link's origin along +x, `length` [m] long -->
  <xacro:macro name="rod" params="name length rgba">
    <link name="${name}">
      <visual>
        <origin xyz="${length / 2} 0 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder radius="${r}" length="${length}"/></geometry>
        <material name="${name}_mat"><color rgba="${rgba}"/></material>
      </visual>
      <inertial>
        <xacro:property name="mass" value="${rho * pi * r**2 * length}"/>
        <origin xyz="${length / 2} 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass * r**2 / 2}" ixy="0" ixz="0"
                 iyy="${mass * (3 * r**2 + length**2) / 12}" iyz="0"
                 izz="${mass * (3 * r**2 + length**2) / 12}"/>
      </inertial>
    </link>
  </xacro:macro>

  <!-- a revolute joint about z at `x` along the parent -->
  <xacro:macro name="pin" params="name parent child x">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${x} 0 0" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-limit}" upper="${limit}" effort="10" velocity="10"/>
    </joint>
  </xacro:macro>

  <!-- a link fixed at `x` along the parent -->
  <xacro:macro name="point" params="name parent x">
    <link name="${name}"/>
    <joint name="${name}_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${x} 0 0"/>
    </joint>
  </xacro:macro>

  <link name="base">
    <visual>
      <origin xyz="0 0 -0.005"/>
      <geometry><cylinder radius="0.012" length="0.006"/></geometry>
      <material name="base_mat"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="$(arg b) 0 -0.005"/>
      <geometry><cylinder radius="0.012" length="0.006"/></geometry>
      <material name="base_mat"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
  </link>

  <xacro:rod name="arm_l" length="$(arg l1)" rgba="0.15 0.35 0.8 1"/>
  <xacro:rod name="fore_l" length="$(arg l2)" rgba="0.15 0.35 0.8 1"/>
  <xacro:rod name="bar" length="$(arg l3)" rgba="0.8 0.15 0.15 1"/>
  <xacro:rod name="arm_r" length="$(arg l4)" rgba="0.15 0.35 0.8 1"/>
  <xacro:rod name="fore_r" length="$(arg l5)" rgba="0.15 0.35 0.8 1"/>

  <xacro:pin name="A" parent="base" child="arm_l" x="0"/>
  <xacro:pin name="E" parent="arm_l" child="fore_l" x="$(arg l1)"/>
  <xacro:pin name="C" parent="fore_l" child="bar" x="$(arg l2)"/>
  <xacro:point name="bar_end" parent="bar" x="$(arg l3)"/>
  <xacro:point name="tool" parent="bar" x="${float('$(arg l3)') / 2}"/>
  <xacro:pin name="B" parent="base" child="arm_r" x="$(arg b)"/>
  <xacro:pin name="F" parent="arm_r" child="fore_r" x="$(arg l4)"/>
  <xacro:point name="fore_r_tip" parent="fore_r" x="$(arg l5)"/>
</robot>
