<?xml version="1.0"?>
<!-- A five-finger right hand: fingers point +z and flex toward +x (the palmar side), index at +y.
     The little finger is coupled: its joints are <mimic>s of the ring finger's. The thumb sits
     at +y near the wrist, pointing up and out, and flexes across the palm. Fingertips are fixed
     shapeless frames. -->
<robot name="five_finger_mimic">
  <link name="palm"><collision><origin xyz="0 0 -0.05"/><geometry><box size="0.02 0.09 0.10"/></geometry></collision></link>
  <link name="index_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="index_mid"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="index_dist"><collision><origin xyz="0 0 0.011"/><geometry><cylinder radius="0.008" length="0.022"/></geometry></collision></link>
  <link name="index_tip"/>
  <link name="middle_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="middle_mid"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="middle_dist"><collision><origin xyz="0 0 0.011"/><geometry><cylinder radius="0.008" length="0.022"/></geometry></collision></link>
  <link name="middle_tip"/>
  <link name="ring_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="ring_mid"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="ring_dist"><collision><origin xyz="0 0 0.011"/><geometry><cylinder radius="0.008" length="0.022"/></geometry></collision></link>
  <link name="ring_tip"/>
  <link name="little_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="little_mid"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="little_dist"><collision><origin xyz="0 0 0.011"/><geometry><cylinder radius="0.008" length="0.022"/></geometry></collision></link>
  <link name="little_tip"/>
  <link name="thumb_meta"><collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.01" length="0.04"/></geometry></collision></link>
  <link name="thumb_prox"><collision><origin xyz="0 0 0.0175"/><geometry><cylinder radius="0.009" length="0.035"/></geometry></collision></link>
  <link name="thumb_dist"><collision><origin xyz="0 0 0.014"/><geometry><cylinder radius="0.009" length="0.028"/></geometry></collision></link>
  <joint name="index_mcp" type="revolute"><parent link="palm"/><child link="index_prox"/><origin xyz="0 0.033 0.002" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="index_pip" type="revolute"><parent link="index_prox"/><child link="index_mid"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.7" effort="5" velocity="2"/></joint>
  <joint name="index_dip" type="revolute"><parent link="index_mid"/><child link="index_dist"/><origin xyz="0 0 0.03" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="index_tip_joint" type="fixed"><parent link="index_dist"/><child link="index_tip"/><origin xyz="0 0 0.022"/></joint>
  <joint name="middle_mcp" type="revolute"><parent link="palm"/><child link="middle_prox"/><origin xyz="0 0.011 0.002" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="middle_pip" type="revolute"><parent link="middle_prox"/><child link="middle_mid"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.7" effort="5" velocity="2"/></joint>
  <joint name="middle_dip" type="revolute"><parent link="middle_mid"/><child link="middle_dist"/><origin xyz="0 0 0.03" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="middle_tip_joint" type="fixed"><parent link="middle_dist"/><child link="middle_tip"/><origin xyz="0 0 0.022"/></joint>
  <joint name="ring_mcp" type="revolute"><parent link="palm"/><child link="ring_prox"/><origin xyz="0 -0.011 0.002" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="ring_pip" type="revolute"><parent link="ring_prox"/><child link="ring_mid"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.7" effort="5" velocity="2"/></joint>
  <joint name="ring_dip" type="revolute"><parent link="ring_mid"/><child link="ring_dist"/><origin xyz="0 0 0.03" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="ring_tip_joint" type="fixed"><parent link="ring_dist"/><child link="ring_tip"/><origin xyz="0 0 0.022"/></joint>
  <joint name="little_mcp" type="revolute"><parent link="palm"/><child link="little_prox"/><origin xyz="0 -0.033 0.002" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.6" effort="5" velocity="2"/><mimic joint="ring_mcp" multiplier="1" offset="0"/></joint>
  <joint name="little_pip" type="revolute"><parent link="little_prox"/><child link="little_mid"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.7" effort="5" velocity="2"/><mimic joint="ring_pip" multiplier="1" offset="0"/></joint>
  <joint name="little_dip" type="revolute"><parent link="little_mid"/><child link="little_dist"/><origin xyz="0 0 0.03" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/><mimic joint="ring_dip" multiplier="1" offset="0"/></joint>
  <joint name="little_tip_joint" type="fixed"><parent link="little_dist"/><child link="little_tip"/><origin xyz="0 0 0.022"/></joint>
  <joint name="thumb_cmc" type="revolute"><parent link="palm"/><child link="thumb_meta"/><origin xyz="0.005 0.045 -0.075" rpy="-0.8 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.2" effort="5" velocity="2"/></joint>
  <joint name="thumb_mcp" type="revolute"><parent link="thumb_meta"/><child link="thumb_prox"/><origin xyz="0 0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.2" effort="5" velocity="2"/></joint>
  <joint name="thumb_ip" type="revolute"><parent link="thumb_prox"/><child link="thumb_dist"/><origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.3" effort="5" velocity="2"/></joint>
</robot>
