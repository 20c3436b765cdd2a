<!--
  The pick-and-place scene: the Katana on the table, the cup of cup_trash.xml without its balls, and a
  coaster (a thin disc fixed to the table) to set it down on. World z = 0 is the table top. The cup and
  the coaster are placed by code (lfd_sim.tasks.pick_place) inside documented regions; the positions
  below are the default placement. See assets/README.md for the numbers.
-->
<mujoco model="katana_cup_coaster">
  <include file="../../assets/katana.xml"/>
  <include file="../../assets/scene_common.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <!-- The full implicit integrator in this scene and the wall's, which includes it (katana.xml's
       implicitfast elsewhere), as in peg_hole.xml: a cup knocked off the table spun up in free flight
       under implicitfast's explicit gyroscopic term and blew up the state when it struck the floor (2 of
       216 trials at hard); implicit, RK4 and Euler held both from the same states. See assets/README.md,
       "Pick and place". -->
  <option integrator="implicit"/>

  <visual>
    <global azimuth="200" elevation="-25"/>
  </visual>

  <asset>
    <material name="cup" rgba="0.9 0.9 0.95 1" reflectance="0"/>
    <material name="coaster" rgba="0.62 0.42 0.25 1" reflectance="0"/>
  </asset>

  <default>
    <!-- the cup's classes, as in cup_trash.xml (the cup block below is generated for both scenes) -->
    <default class="scene">
      <geom contype="1" conaffinity="1" condim="3" friction="0.8 0.005 0.0001"/>
      <default class="cup_wall">
        <geom type="box" size="0.002 0.0066 0.045" material="cup" friction="1.0 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0.5 -0.5 2.0" dir="-0.2 0.3 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <camera name="front" pos="1.3 -0.55 0.7" xyaxes="0.5131 0.8583 -0.0000 -0.4298 0.2569 0.8656"/>
    <camera name="side" pos="0.45 -1.2 0.55" xyaxes="0.9997 0.0250 -0.0000 -0.0088 0.3509 0.9364"/>
    <camera name="top" pos="0.45 0 1.3" xyaxes="0 -1 0 1 0 0"/>
    <camera name="agentview" pos="1.0 0 0.75" xyaxes="0 1.0000 0 -0.7725 0 0.6350" fovy="45"/>

    <!-- generated: cup (by make_cup.py; edit the script, not these lines) -->
    <body name="cup" pos="0.46222 0.21554 0" childclass="scene">
      <freejoint name="cup"/>
      <inertial pos="0 0 0.04" mass="0.06" diaginertia="6.9e-5 6.9e-5 5.8e-5"/>
      <geom name="cup_bottom" type="cylinder" size="0.033 0.002" pos="0 0 0.002" material="cup"/>
      <geom class="cup_wall" pos="0.03100 0.00000 0.045" euler="0 0 0.00000"/>
      <geom class="cup_wall" pos="0.02864 0.01186 0.045" euler="0 0 0.39270"/>
      <geom class="cup_wall" pos="0.02192 0.02192 0.045" euler="0 0 0.78540"/>
      <geom class="cup_wall" pos="0.01186 0.02864 0.045" euler="0 0 1.17810"/>
      <geom class="cup_wall" pos="0.00000 0.03100 0.045" euler="0 0 1.57080"/>
      <geom class="cup_wall" pos="-0.01186 0.02864 0.045" euler="0 0 1.96350"/>
      <geom class="cup_wall" pos="-0.02192 0.02192 0.045" euler="0 0 2.35619"/>
      <geom class="cup_wall" pos="-0.02864 0.01186 0.045" euler="0 0 2.74889"/>
      <geom class="cup_wall" pos="-0.03100 0.00000 0.045" euler="0 0 3.14159"/>
      <geom class="cup_wall" pos="-0.02864 -0.01186 0.045" euler="0 0 3.53429"/>
      <geom class="cup_wall" pos="-0.02192 -0.02192 0.045" euler="0 0 3.92699"/>
      <geom class="cup_wall" pos="-0.01186 -0.02864 0.045" euler="0 0 4.31969"/>
      <geom class="cup_wall" pos="-0.00000 -0.03100 0.045" euler="0 0 4.71239"/>
      <geom class="cup_wall" pos="0.01186 -0.02864 0.045" euler="0 0 5.10509"/>
      <geom class="cup_wall" pos="0.02192 -0.02192 0.045" euler="0 0 5.49779"/>
      <geom class="cup_wall" pos="0.02864 -0.01186 0.045" euler="0 0 5.89049"/>
    </body>
    <!-- end generated: cup -->

    <!-- Coaster: a cork disc 90 mm across and 4 mm thick, fixed to the table (its position is set in
         model.body_pos before a trial); its top, 4 mm above the table, is where the cup is set down. -->
    <body name="coaster" pos="0.46222 -0.21554 0" childclass="scene">
      <geom name="coaster" type="cylinder" size="0.045 0.002" pos="0 0 0.002" material="coaster"/>
    </body>
  </worldbody>
</mujoco>
