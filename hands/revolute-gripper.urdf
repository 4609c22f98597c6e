<?xml version="1.0"?>
<!-- written by scripts/make_gripper_urdfs.py -->
<robot name="revolute-gripper">
  <link name="palm">
    <collision name="palm_0"><origin xyz="0 0 0.035"/><geometry><box size="0.04 0.07 0.07"/></geometry></collision>
  </link>
  <link name="l_finger_link">
    <collision name="l_finger_link_0"><origin xyz="0 0 0.03"/><geometry><box size="0.016 0.01 0.06"/></geometry></collision>
  </link>
  <link name="l_finger_tip_link">
    <collision name="l_finger_tip_link_0"><origin xyz="0 -0.007 0.0175"/><geometry><box size="0.016 0.01 0.035"/></geometry></collision>
  </link>
  <joint name="l_finger_joint" type="revolute">
    <parent link="palm"/>
    <child link="l_finger_link"/>
    <origin xyz="0 0.02 0.07" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.548" effort="1000" velocity="0.5"/>
  </joint>
  <joint name="l_finger_tip_joint" type="revolute">
    <parent link="l_finger_link"/>
    <child link="l_finger_tip_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.548" effort="1000" velocity="0.5"/>
    <mimic joint="l_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="r_finger_link">
    <collision name="r_finger_link_0"><origin xyz="0 0 0.03"/><geometry><box size="0.016 0.01 0.06"/></geometry></collision>
  </link>
  <link name="r_finger_tip_link">
    <collision name="r_finger_tip_link_0"><origin xyz="0 0.007 0.0175"/><geometry><box size="0.016 0.01 0.035"/></geometry></collision>
  </link>
  <joint name="r_finger_joint" type="revolute">
    <parent link="palm"/>
    <child link="r_finger_link"/>
    <origin xyz="0 -0.02 0.07" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.548" effort="1000" velocity="0.5"/>
    <mimic joint="l_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="r_finger_tip_joint" type="revolute">
    <parent link="r_finger_link"/>
    <child link="r_finger_tip_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.548" effort="1000" velocity="0.5"/>
    <mimic joint="l_finger_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
