<?xml version="1.0"?>
<robot name="arm_control_2dof">
  <link name="base_link" />
  <link name="link1">
    <inertial>
      <origin xyz="0.049120820811350364 2.333861484421103e-21 -3.993661581356612e-10" rpy="0 0 0" /><mass value="0.09500000009552535" /><inertia ixx="0.022699999999574363" ixy="5.6353717919601565e-22" ixz="-1.8636336580158473e-12" iyy="0.022699750631581313" iyz="3.424090383061789e-21" izz="0.022685122521671024" /></inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.060848136041991935 2.2447785691135178e-21 3.396192138443654e-11" rpy="0 0 0" /><mass value="0.46837917887889413" /><inertia ixx="0.02270000000005937" ixy="-1.5855927166763871e-21" ixz="9.6791491646542e-13" iyy="0.022890827984470462" iyz="-6.254201759877797e-21" izz="0.02189082812300305" /></inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="base_link" />
    <child link="link1" />
    <origin xyz="0.0 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit effort="1.18" velocity="100.0" />
    <dynamics damping="0.23999999986777473" friction="7.260859737439608e-16" />
  </joint>
  <joint name="joint2" type="continuous">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0.095 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit effort="1.18" velocity="100.0" />
    <dynamics damping="0.16000000008586476" friction="1.1636880375920643e-15" />
  </joint>
</robot>
