<!--
  Experiment I (thesis section 4.2): the Katana on a table, drawing a figure eight in the air.
  World z = 0 is the table top, as in cup_trash.xml.
-->
<mujoco model="katana_figure_eight">
  <include file="katana.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.8 0.76" rgb2="0.74 0.72 0.68" width="256" height="256"/>
    <material name="table" texture="grid" texrepeat="8 8" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.15 0.15 0.2" width="64" height="64"/>
  </asset>

  <worldbody>
    <camera name="front" pos="0.95 -0.45 0.62" xyaxes="0.6472 0.7623 -0.0000 -0.4269 0.3625 0.8285"/>
    <camera name="top" pos="0.54 0 0.9" xyaxes="0 -1 0 1 0 0"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" rgba="0.5 0.5 0.5 1"/>
    <geom name="table" type="box" size="0.6 0.7 0.375" pos="0.35 0 -0.375" material="table" friction="0.8 0.005 0.0001"/>
  </worldbody>
</mujoco>
