<!--
  Experiment I (thesis section 4.2): the Katana on a table, drawing a figure eight in the air.
  World z = 0 is the table top, as in cup_trash.xml.
-->
<mujoco model="katana_figure_eight">
  <include file="../../assets/katana.xml"/>
  <include file="../../assets/scene_common.xml"/>
  <compiler angle="radian" autolimits="true"/>

  <worldbody>
    <camera name="front" pos="0.95 -0.45 0.62" xyaxes="0.6472 0.7623 -0.0000 -0.4269 0.3625 0.8285"/>
    <camera name="top" pos="0.54 0 0.9" xyaxes="0 -1 0 1 0 0"/>
    <camera name="agentview" pos="1.2 0 0.75" xyaxes="0 1.0000 0 -0.5300 0 0.8480" fovy="45"/>
  </worldbody>
</mujoco>
