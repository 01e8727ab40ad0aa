<?xml version="1.0"?>
<!-- A two-finger parallel gripper: two prismatic fingers, the right one a <mimic> of the left,
     fixed fingertip pads and a fixed camera mount on the palm (both fold into their bodies). -->
<robot name="parallel_gripper">
  <link name="hand"><collision><origin xyz="0 0 0.015"/><geometry><box size="0.10 0.04 0.03"/></geometry></collision></link>
  <link name="camera_mount"><collision><origin xyz="0 0 0"/><geometry><box size="0.02 0.01 0.02"/></geometry></collision></link>
  <link name="left_finger"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="left_pad"><collision><geometry><box size="0.004 0.02 0.02"/></geometry></collision></link>
  <link name="right_finger"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="right_pad"><collision><geometry><box size="0.004 0.02 0.02"/></geometry></collision></link>
  <joint name="camera_joint" type="fixed"><parent link="hand"/><child link="camera_mount"/><origin xyz="0 -0.03 0.015"/></joint>
  <joint name="left_slide" type="prismatic"><parent link="hand"/><child link="left_finger"/>
    <origin xyz="-0.045 0 0.03"/><axis xyz="1 0 0"/><limit lower="0" upper="0.035" effort="20" velocity="0.2"/></joint>
  <joint name="left_pad_joint" type="fixed"><parent link="left_finger"/><child link="left_pad"/><origin xyz="0.007 0 0.04"/></joint>
  <joint name="right_slide" type="prismatic"><parent link="hand"/><child link="right_finger"/>
    <origin xyz="0.045 0 0.03"/><axis xyz="-1 0 0"/><limit lower="0" upper="0.035" effort="20" velocity="0.2"/>
    <mimic joint="left_slide" multiplier="1" offset="0"/></joint>
  <joint name="right_pad_joint" type="fixed"><parent link="right_finger"/><child link="right_pad"/><origin xyz="-0.007 0 0.04"/></joint>
</robot>
