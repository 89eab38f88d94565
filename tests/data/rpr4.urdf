<?xml version="1.0"?>
<!-- planar 4-RPR: four radial legs meet at the platform centre at rz = 0, an actuation
     singularity (no leg force makes a moment about the centre); tests/test_kinematics_singular.py -->
<robot name="rpr4">
  <link name="base"/>
  <link name="leg1"/>
  <link name="slider1"/>
  <link name="leg2"/>
  <link name="slider2"/>
  <link name="leg3"/>
  <link name="slider3"/>
  <link name="leg4"/>
  <link name="slider4"/>
  <link name="platform"/>
  <joint name="R1" type="revolute"><parent link="base"/><child link="leg1"/>
    <origin xyz="1 1 0" rpy="0 0 -2.356194490192345"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="P1" type="prismatic"><parent link="leg1"/><child link="slider1"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.2" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="R2" type="revolute"><parent link="base"/><child link="leg2"/>
    <origin xyz="-1 1 0" rpy="0 0 -0.785398163397448"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="P2" type="prismatic"><parent link="leg2"/><child link="slider2"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.2" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="R3" type="revolute"><parent link="base"/><child link="leg3"/>
    <origin xyz="-1 -1 0" rpy="0 0 0.785398163397448"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="P3" type="prismatic"><parent link="leg3"/><child link="slider3"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.2" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="R4" type="revolute"><parent link="base"/><child link="leg4"/>
    <origin xyz="1 -1 0" rpy="0 0 2.356194490192345"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="P4" type="prismatic"><parent link="leg4"/><child link="slider4"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.2" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="T1" type="revolute"><parent link="slider1"/><child link="platform"/>
    <origin xyz="0 0 0" rpy="0 0 2.356194490192345"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
</robot>
