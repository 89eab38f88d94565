<?xml version="1.0"?>
<!-- The planar 4-RPR of rpr4.urdf with its base turned by the argument `beta` [rad] about the
     centre: its actuation singularity (every leg through the platform centre, no moment held)
     moves to the platform angle rz = beta. At beta = 0 this is rpr4.urdf.
     tests/test_sweeps_*.py: designs whose singularity a path crosses between two samples. -->
<robot name="rpr4_param" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="beta" default="0.0"/>
  <xacro:property name="beta" value="${float(xacro.arg('beta'))}"/>

  <xacro:macro name="leg" params="k corner">
    <link name="leg${k}"/>
    <link name="slider${k}"/>
    <!-- base corner k at sqrt(2) (cos, sin)(corner + beta), the leg along the diagonal -->
    <joint name="R${k}" type="revolute"><parent link="base"/><child link="leg${k}"/>
      <origin xyz="${sqrt(2) * cos(corner + beta)} ${sqrt(2) * sin(corner + beta)} 0"
              rpy="0 0 ${corner + pi + beta}"/>
      <axis xyz="0 0 1"/>
      <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
    <joint name="P${k}" type="prismatic"><parent link="leg${k}"/><child link="slider${k}"/>
      <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
      <limit lower="0.2" upper="2.5" effort="1" velocity="1"/></joint>
  </xacro:macro>

  <link name="base"/>
  <xacro:leg k="1" corner="${pi / 4}"/>
  <xacro:leg k="2" corner="${3 * pi / 4}"/>
  <xacro:leg k="3" corner="${-3 * pi / 4}"/>
  <xacro:leg k="4" corner="${-pi / 4}"/>
  <link name="platform"/>
  <!-- the platform square at rz = 0 whatever beta: leg 1 points at -3 pi / 4 + beta -->
  <joint name="T1" type="revolute"><parent link="slider1"/><child link="platform"/>
    <origin xyz="0 0 0" rpy="0 0 ${3 * pi / 4 - beta}"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
</robot>
