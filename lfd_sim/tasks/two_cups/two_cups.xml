<!--
  The two-cups scene: grasp-empty's (cup_trash.xml) with a second cup holding its own 12 balls.
  World z = 0 is the table top. The bin stands between the two cups: cup a on its left (positive
  azimuth), cup b on its right. All three are placed by code (lfd_sim.tasks.two_cups_scene) inside
  documented regions; the positions below are the default placement. See assets/README.md.
-->
<mujoco model="katana_two_cups">
  <include file="../../assets/katana.xml"/>
  <include file="../../assets/scene_common.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <size memory="20M"/>
  <!-- The full implicit integrator in this scene (as in cup_trash.xml), as in cup_coaster.xml and peg_hole.xml
       (katana.xml's implicitfast elsewhere): a held cup pressed into the bin's wall slipped from the
       pads and, falling, spun up from 186 to 3,600 rad/s in one sample under implicitfast's explicit
       gyroscopic term (1 of 1,010 trials at hard); implicit, RK4 and Euler held it from the same
       inputs. See assets/README.md, "Contact stability". -->
  <option integrator="implicit"/>

  <visual>
    <!-- The free camera's view of this scene; the render settings themselves are katana.xml's. -->
    <global azimuth="200" elevation="-25"/>
  </visual>

  <asset>
    <material name="cup" rgba="0.9 0.9 0.95 1" reflectance="0"/>
    <material name="trash" rgba="0.25 0.45 0.8 1" reflectance="0"/>
    <material name="ball" rgba="0.9 0.15 0.1 1" reflectance="0"/>
  </asset>

  <default>
    <default class="scene">
      <geom contype="1" conaffinity="1" condim="3" friction="0.8 0.005 0.0001"/>
      <default class="cup_wall">
        <!-- 16 flat staves of a 66 mm cup, 4 mm thick, 90 mm tall. -->
        <geom type="box" size="0.002 0.0066 0.045" material="cup" friction="1.0 0.005 0.0001"/>
      </default>
      <default class="trash_wall">
        <geom type="box" material="trash"/>
      </default>
      <default class="ball">
        <geom type="sphere" size="0.008" mass="0.003" material="ball" friction="0.4 0.002 0.0001" solref="0.004 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0.5 -0.5 2.0" dir="-0.2 0.3 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <camera name="front" pos="1.3 -0.55 0.7" xyaxes="0.5131 0.8583 -0.0000 -0.4298 0.2569 0.8656"/>
    <camera name="side" pos="0.45 -1.2 0.55" xyaxes="0.9997 0.0250 -0.0000 -0.0088 0.3509 0.9364"/>
    <camera name="top" pos="0.45 0 1.3" xyaxes="0 -1 0 1 0 0"/>
    <camera name="agentview" pos="1.0 0 0.75" xyaxes="0 1.0000 0 -0.7725 0 0.6350" fovy="45"/>

    <!-- Two cups, each its bottom plate and staves; free bodies held only by contact. -->
    <!-- generated: cup_a (by make_cup.py; edit the script, not these lines) -->
    <body name="cup_a" pos="0.41765 0.32630 0" childclass="scene">
      <freejoint name="cup_a"/>
      <inertial pos="0 0 0.04" mass="0.06" diaginertia="6.9e-5 6.9e-5 5.8e-5"/>
      <geom name="cup_a_bottom" type="cylinder" size="0.033 0.002" pos="0 0 0.002" material="cup"/>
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
    <!-- end generated: cup_a -->
    <!-- generated: cup_b (by make_cup.py; edit the script, not these lines) -->
    <body name="cup_b" pos="0.41765 -0.32630 0" childclass="scene">
      <freejoint name="cup_b"/>
      <inertial pos="0 0 0.04" mass="0.06" diaginertia="6.9e-5 6.9e-5 5.8e-5"/>
      <geom name="cup_b_bottom" type="cylinder" size="0.033 0.002" pos="0 0 0.002" material="cup"/>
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
    <!-- end generated: cup_b -->

    <!-- Trash bin: open box, 180 mm x 180 mm inside, 70 mm tall walls; fixed to the table. -->
    <body name="trash" pos="0.54000 0.00000 0" childclass="scene">
      <geom name="trash_floor" class="trash_wall" size="0.095 0.095 0.0025" pos="0 0 0.0025"/>
      <geom name="trash_wall_px" class="trash_wall" size="0.0025 0.095 0.035" pos="0.0925 0 0.035"/>
      <geom name="trash_wall_nx" class="trash_wall" size="0.0025 0.095 0.035" pos="-0.0925 0 0.035"/>
      <geom name="trash_wall_py" class="trash_wall" size="0.09 0.0025 0.035" pos="0 0.0925 0.035"/>
      <geom name="trash_wall_ny" class="trash_wall" size="0.09 0.0025 0.035" pos="0 -0.0925 0.035"/>
      <site name="trash_inside" type="box" size="0.09 0.09 0.035" pos="0 0 0.035" rgba="0 0 0 0" group="4"/>
    </body>

    <!-- 12 balls in each cup, 16 mm, 3 g, stacked in three layers. -->
    <!-- generated: balls_a (by make_cup.py; edit the script, not these lines) -->
    <body name="ball_a00" pos="0.42645 0.33510 0.01250"><freejoint name="ball_a00"/><geom class="ball"/></body>
    <body name="ball_a01" pos="0.40885 0.33510 0.01250"><freejoint name="ball_a01"/><geom class="ball"/></body>
    <body name="ball_a02" pos="0.40885 0.31750 0.01250"><freejoint name="ball_a02"/><geom class="ball"/></body>
    <body name="ball_a03" pos="0.42645 0.31750 0.01250"><freejoint name="ball_a03"/><geom class="ball"/></body>
    <body name="ball_a04" pos="0.41765 0.33875 0.02970"><freejoint name="ball_a04"/><geom class="ball"/></body>
    <body name="ball_a05" pos="0.40520 0.32630 0.02970"><freejoint name="ball_a05"/><geom class="ball"/></body>
    <body name="ball_a06" pos="0.41765 0.31386 0.02970"><freejoint name="ball_a06"/><geom class="ball"/></body>
    <body name="ball_a07" pos="0.43009 0.32630 0.02970"><freejoint name="ball_a07"/><geom class="ball"/></body>
    <body name="ball_a08" pos="0.40885 0.33510 0.04690"><freejoint name="ball_a08"/><geom class="ball"/></body>
    <body name="ball_a09" pos="0.40885 0.31750 0.04690"><freejoint name="ball_a09"/><geom class="ball"/></body>
    <body name="ball_a10" pos="0.42645 0.31750 0.04690"><freejoint name="ball_a10"/><geom class="ball"/></body>
    <body name="ball_a11" pos="0.42645 0.33510 0.04690"><freejoint name="ball_a11"/><geom class="ball"/></body>
    <!-- end generated: balls_a -->
    <!-- generated: balls_b (by make_cup.py; edit the script, not these lines) -->
    <body name="ball_b00" pos="0.42645 -0.31750 0.01250"><freejoint name="ball_b00"/><geom class="ball"/></body>
    <body name="ball_b01" pos="0.40885 -0.31750 0.01250"><freejoint name="ball_b01"/><geom class="ball"/></body>
    <body name="ball_b02" pos="0.40885 -0.33510 0.01250"><freejoint name="ball_b02"/><geom class="ball"/></body>
    <body name="ball_b03" pos="0.42645 -0.33510 0.01250"><freejoint name="ball_b03"/><geom class="ball"/></body>
    <body name="ball_b04" pos="0.41765 -0.31386 0.02970"><freejoint name="ball_b04"/><geom class="ball"/></body>
    <body name="ball_b05" pos="0.40520 -0.32630 0.02970"><freejoint name="ball_b05"/><geom class="ball"/></body>
    <body name="ball_b06" pos="0.41765 -0.33875 0.02970"><freejoint name="ball_b06"/><geom class="ball"/></body>
    <body name="ball_b07" pos="0.43009 -0.32630 0.02970"><freejoint name="ball_b07"/><geom class="ball"/></body>
    <body name="ball_b08" pos="0.40885 -0.31750 0.04690"><freejoint name="ball_b08"/><geom class="ball"/></body>
    <body name="ball_b09" pos="0.40885 -0.33510 0.04690"><freejoint name="ball_b09"/><geom class="ball"/></body>
    <body name="ball_b10" pos="0.42645 -0.33510 0.04690"><freejoint name="ball_b10"/><geom class="ball"/></body>
    <body name="ball_b11" pos="0.42645 -0.31750 0.04690"><freejoint name="ball_b11"/><geom class="ball"/></body>
    <!-- end generated: balls_b -->
  </worldbody>
</mujoco>
