<?xml version="1.0"?>
<robot name="pieces">
  <link name="base_link">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
    <visual>
      <geometry><mesh filename="pieces_mm.obj" scale="0.001 0.001 0.001"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="pieces_mm.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
</robot>
