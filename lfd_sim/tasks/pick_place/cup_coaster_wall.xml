<!--
  Pick and place over a wall: cup_coaster.xml (the Katana, the table, the cup, the coaster) and a wall
  between the cup and the coaster. The wall's body origin is its top centre; lfd_sim.tasks.pick_place_scene
  sets its place, turn and height before a trial (the numbers below are the default: 7.5 cm tall).
-->
<mujoco model="katana_cup_coaster_wall">
  <include file="cup_coaster.xml"/>

  <asset>
    <material name="wall" rgba="0.45 0.6 0.45 1" reflectance="0"/>
  </asset>

  <worldbody>
    <!-- A board 16 cm long, 1 cm thick, standing radially on the table. -->
    <body name="wall" pos="0.53 0 0.075" childclass="scene">
      <geom name="wall" type="box" size="0.08 0.005 0.0375" pos="0 0 -0.0375" material="wall"/>
    </body>
  </worldbody>
</mujoco>
