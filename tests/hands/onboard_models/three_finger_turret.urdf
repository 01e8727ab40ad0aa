<?xml version="1.0"?>
<!-- A three-finger hand: finger A (+y) on a fixed base opposes fingers B and C (-y), whose bases turn
     about the palm normal (+z) inside the palm (C mirrors B by a <mimic> with multiplier -1).
     Finger C's distal axis is reversed (it closes toward its lower limit). -->
<robot name="three_finger_turret">
  <link name="palm"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.10 0.10 0.04"/></geometry></collision></link>
  <link name="a_base"><collision><origin xyz="0 0 -0.006"/><geometry><cylinder radius="0.012" length="0.012"/></geometry></collision></link>
  <link name="a_prox"><collision><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.009" length="0.05"/></geometry></collision></link>
  <link name="a_mid"><collision><origin xyz="0 0 0.0175"/><geometry><cylinder radius="0.009" length="0.035"/></geometry></collision></link>
  <link name="a_dist"><collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision></link>
  <link name="b_base"><collision><origin xyz="0 0 0.006"/><geometry><cylinder radius="0.012" length="0.012"/></geometry></collision></link>
  <link name="b_prox"><collision><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.009" length="0.05"/></geometry></collision></link>
  <link name="b_mid"><collision><origin xyz="0 0 0.0175"/><geometry><cylinder radius="0.009" length="0.035"/></geometry></collision></link>
  <link name="b_dist"><collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision></link>
  <link name="c_base"><collision><origin xyz="0 0 0.006"/><geometry><cylinder radius="0.012" length="0.012"/></geometry></collision></link>
  <link name="c_prox"><collision><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.009" length="0.05"/></geometry></collision></link>
  <link name="c_mid"><collision><origin xyz="0 0 0.0175"/><geometry><cylinder radius="0.009" length="0.035"/></geometry></collision></link>
  <link name="c_dist"><collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision></link>
  <joint name="a_base_joint" type="fixed"><parent link="palm"/><child link="a_base"/><origin xyz="0.0 0.035 0.04"/></joint>
  <joint name="a_j1" type="revolute"><parent link="a_base"/><child link="a_prox"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="1.4" effort="5" velocity="2"/></joint>
  <joint name="a_j2" type="revolute"><parent link="a_prox"/><child link="a_mid"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="a_j3" type="revolute"><parent link="a_mid"/><child link="a_dist"/><origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.2" effort="5" velocity="2"/></joint>
  <joint name="b_turn" type="revolute"><parent link="palm"/><child link="b_base"/><origin xyz="-0.03 -0.035 0.028" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="5" velocity="2"/></joint>
  <joint name="b_j1" type="revolute"><parent link="b_base"/><child link="b_prox"/><origin xyz="0 0 0.012" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-0.2" upper="1.4" effort="5" velocity="2"/></joint>
  <joint name="b_j2" type="revolute"><parent link="b_prox"/><child link="b_mid"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="b_j3" type="revolute"><parent link="b_mid"/><child link="b_dist"/><origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.2" effort="5" velocity="2"/></joint>
  <joint name="c_turn" type="revolute"><parent link="palm"/><child link="c_base"/><origin xyz="0.03 -0.035 0.028" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="5" velocity="2"/><mimic joint="b_turn" multiplier="-1" offset="0"/></joint>
  <joint name="c_j1" type="revolute"><parent link="c_base"/><child link="c_prox"/><origin xyz="0 0 0.012" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="-0.2" upper="1.4" effort="5" velocity="2"/></joint>
  <joint name="c_j2" type="revolute"><parent link="c_prox"/><child link="c_mid"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="1.5" effort="5" velocity="2"/></joint>
  <joint name="c_j3" type="revolute"><parent link="c_mid"/><child link="c_dist"/><origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="0" effort="5" velocity="2"/></joint>
</robot>
