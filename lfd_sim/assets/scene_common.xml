<!--
  The room both scenes stand in: floor, sky and the table, whose top is world z = 0 (the robot's
  base plate stands on it). Included by cup_trash.xml and figure_eight.xml right after katana.xml,
  so that its texture, material and geoms come first in the compiled model as they always have.
  It uses no default class, so it compiles the same in either scene.
-->
<mujoco model="scene_common">
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.8 0.76" rgb2="0.74 0.72 0.68" width="256" height="256"/>
    <material name="table" texture="grid" texrepeat="8 8" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.15 0.15 0.2" width="64" height="64"/>
  </asset>

  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" rgba="0.5 0.5 0.5 1"/>
    <!-- Table: 1.2 m x 1.4 m, top at z = 0. -->
    <geom name="table" type="box" size="0.6 0.7 0.375" pos="0.35 0 -0.375" material="table" friction="0.8 0.005 0.0001"/>
  </worldbody>
</mujoco>
