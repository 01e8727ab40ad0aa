<?xml version="1.0"?>
<!-- Four parallel fingers that all flex toward +x, no thumb: no chain opposes the others. -->
<robot name="four_parallel">
  <link name="palm"><collision><origin xyz="0 0 -0.04"/><geometry><box size="0.02 0.09 0.08"/></geometry></collision></link>
  <link name="f1_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="f1_dist"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="f2_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="f2_dist"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="f3_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="f3_dist"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="f4_prox"><collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.008" length="0.045"/></geometry></collision></link>
  <link name="f4_dist"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <joint name="f1_mcp" type="revolute"><parent link="palm"/><child link="f1_prox"/><origin xyz="0 0.033 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f1_pip" type="revolute"><parent link="f1_prox"/><child link="f1_dist"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f2_mcp" type="revolute"><parent link="palm"/><child link="f2_prox"/><origin xyz="0 0.011 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f2_pip" type="revolute"><parent link="f2_prox"/><child link="f2_dist"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f3_mcp" type="revolute"><parent link="palm"/><child link="f3_prox"/><origin xyz="0 -0.011 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f3_pip" type="revolute"><parent link="f3_prox"/><child link="f3_dist"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f4_mcp" type="revolute"><parent link="palm"/><child link="f4_prox"/><origin xyz="0 -0.033 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
  <joint name="f4_pip" type="revolute"><parent link="f4_prox"/><child link="f4_dist"/><origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.6" effort="5" velocity="2"/></joint>
</robot>
