<?xml version="1.0"?>
<!-- written by scripts/make_gripper_urdfs.py -->
<robot name="mimic-jaw">
  <link name="hand">
    <collision name="hand_0"><origin xyz="0 0 0.03"/><geometry><box size="0.06 0.2 0.06"/></geometry></collision>
  </link>
  <link name="leftfinger">
    <collision name="leftfinger_0"><origin xyz="0 0.014 0.027"/><geometry><box size="0.02 0.012 0.054"/></geometry></collision>
  </link>
  <link name="rightfinger">
    <collision name="rightfinger_0"><origin xyz="0 -0.014 0.027"/><geometry><box size="0.02 0.012 0.054"/></geometry></collision>
  </link>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand"/>
    <child link="leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand"/>
    <child link="rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_joint1" multiplier="1" offset="0"/>
  </joint>
</robot>
