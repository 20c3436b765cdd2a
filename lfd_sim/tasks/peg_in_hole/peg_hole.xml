<!--
  Peg in hole: the Katana on the table, a wooden peg standing on it and a block with a round hole,
  fixed to the table. World z = 0 is the table top. The peg and the block are placed by code
  (lfd_sim.tasks.peg_scene) inside documented regions, the block also turned about its vertical axis;
  the positions below are the default placement. See assets/README.md for the numbers and their reasons.
-->
<mujoco model="katana_peg_hole">
  <include file="../../assets/katana.xml"/>
  <include file="../../assets/scene_common.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <!-- The full implicit integrator in this scene (katana.xml's implicitfast elsewhere): it also takes the
       velocity derivative of the Coriolis and gyroscopic forces, which implicitfast leaves explicit. The
       peg is a light cylinder whose inertia about its axis is an eighth of that about a diameter; tumbling
       (dropped, or rocking on an edge in the hole's mouth) the explicit gyroscopic term fed its spin until
       the state blew up (16 of 60 trials at hard). See assets/README.md, "Peg in hole". -->
  <option integrator="implicit"/>

  <visual>
    <global azimuth="200" elevation="-25"/>
  </visual>

  <asset>
    <material name="peg" rgba="0.85 0.62 0.35 1" reflectance="0"/>
    <material name="block" rgba="0.35 0.45 0.6 1" reflectance="0"/>
  </asset>

  <default>
    <default class="scene">
      <!-- wood on wood and on the painted block: 0.5 (the pads, priority 1, keep their own 1.2 on the peg) -->
      <geom contype="1" conaffinity="1" condim="3" friction="0.5 0.005 0.0001"/>
      <default class="block_wall">
        <!-- the hole's 16 staves: 3 mm thick (radially), 8 mm wide, from the table to the chamfer -->
        <geom type="box" size="0.0015 0.004 0.0185" material="block"/>
      </default>
      <default class="block_chamfer">
        <!-- the 45 deg chamfer at the mouth, 3 mm wide and deep: 16 boards tilted outward -->
        <geom type="box" size="0.0015 0.0045 0.00212" material="block"/>
      </default>
      <default class="block_frame">
        <geom type="box" material="block"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0.5 -0.5 2.0" dir="-0.2 0.3 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <camera name="front" pos="1.3 -0.55 0.7" xyaxes="0.5131 0.8583 -0.0000 -0.4298 0.2569 0.8656"/>
    <camera name="side" pos="0.45 -1.2 0.55" xyaxes="0.9997 0.0250 -0.0000 -0.0088 0.3509 0.9364"/>
    <camera name="top" pos="0.45 0 1.3" xyaxes="0 -1 0 1 0 0"/>
    <camera name="agentview" pos="1.0 0 0.75" xyaxes="0 1.0000 0 -0.7725 0 0.6350" fovy="45"/>
    <camera name="close" pos="0.75 -0.45 0.3" xyaxes="0.7071 0.7071 0 -0.3 0.3 0.9055"/>

    <!-- Peg: a wooden cylinder 30 mm across and 100 mm tall, 50 g, standing on the table; its body
         origin is the centre of its bottom face. Free: the fingers hold it by friction alone. -->
    <body name="peg" pos="0.48436 0.21565 0" childclass="scene">
      <freejoint name="peg"/>
      <geom name="peg" type="cylinder" size="0.015 0.05" pos="0 0 0.05" mass="0.05" material="peg"/>
    </body>

    <!-- Block: 80 mm square and 40 mm tall, fixed to the table (its position and turn are set in
         model.body_pos and body_quat before a trial), with a round hole through it to the table:
         34 mm across (2 mm clearance a side around the peg) below a chamfer that opens it to 40 mm at
         the top. The hole's wall is 16 staves whose inner faces lie 17 mm from the axis, the chamfer 16
         boards at 45 deg from 17 mm 3 mm below the top to 20 mm at the top; four frame boxes and four
         corner boxes make the square outline and the top face around the mouth. -->
    <body name="block" pos="0.48436 -0.21565 0" childclass="scene">
      <replicate count="16" euler="0 0 0.39269908">
        <geom class="block_wall" pos="0.0185 0 0.0185"/>
      </replicate>
      <replicate count="16" euler="0 0 0.39269908">
        <geom class="block_chamfer" pos="0.01956 0 0.03744" euler="0 0.78539816 0"/>
      </replicate>
      <geom name="block_top" class="block_frame" size="0.04 0.01 0.02" pos="0 0.03 0.02"/>
      <geom class="block_frame" size="0.04 0.01 0.02" pos="0 -0.03 0.02"/>
      <geom class="block_frame" size="0.01 0.02 0.02" pos="0.03 0 0.02"/>
      <geom class="block_frame" size="0.01 0.02 0.02" pos="-0.03 0 0.02"/>
      <replicate count="4" euler="0 0 1.57079633">
        <geom class="block_frame" size="0.004 0.006 0.02" pos="0.01768 0.01768 0.02" euler="0 0 0.78539816"/>
      </replicate>
    </body>
  </worldbody>
</mujoco>
