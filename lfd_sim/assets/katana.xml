<!--
  Neuronics Katana 6M180: five revolute joints and a two-finger parallel gripper.
  Where every number comes from is in assets/README.md.

  Convention: qpos of joint1..joint5 are the thesis's encoder angles theta1..theta5 [rad]
  (appendix B.1). The tree is written with the arm pointing straight up, which is the
  configuration theta = (0, pi/2, pi, pi, pi); each joint's `ref` is its angle there,
  so MuJoCo rotates each link by (theta - ref) and no conversion layer is needed.
-->
<mujoco model="katana_6m180">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="katana">
      <joint damping="1.0" armature="0.02" frictionloss="0.05"/>
      <!-- Position servos: kp [N m/rad], kv [N m s/rad]; the speed limit is enforced by the planners. -->
      <position kp="400" kv="20" inheritrange="1" forcerange="-30 30"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" rgba="0.15 0.15 0.17 1"/>
        <default class="visual_accent">
          <geom rgba="0.85 0.55 0.1 1"/>
        </default>
      </default>
      <default class="collision">
        <geom type="capsule" group="3" density="0" condim="3" friction="0.6 0.005 0.0001"/>
        <default class="pad">
          <!-- Finger pads hold the cup by friction: torsional and rolling friction (condim 6),
               elliptic cones and impratio 10 set in <option>. solref 0.01 = 5 timesteps: at 0.004 (2 steps,
               the least MuJoCo allows) the pads' contact with the cup blew up in 4% of the trials at the
               hard level (assets/README.md); 0.01 presses a pad 0.3 mm into the cup under the grip. -->
          <geom type="box" condim="6" friction="1.2 0.02 0.001" solref="0.01 1" solimp="0.95 0.99 0.001" priority="1"
                rgba="0.2 0.6 0.2 1"/>
        </default>
        <default class="finger_collision">
          <!-- The aluminium finger behind the pad: as stiff as the pads and in charge of its contacts (priority),
               or a 4 mm wall of the cup sinks 3-12 mm into it under the grip (the default contact's softness). -->
          <geom type="box" solref="0.01 1" solimp="0.95 0.99 0.001" priority="1"/>
        </default>
      </default>
      <default class="wrist">
        <joint damping="0.3" armature="0.005" frictionloss="0.02"/>
        <position kp="100" kv="4" forcerange="-10 10"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.06" damping="2" armature="0.01" frictionloss="0.1"/>
      </default>
    </default>
  </default>

  <visual>
    <!-- Render settings for software (llvmpipe) rendering, used by the robot alone and by every scene:
         no shadows (6x faster: 6 ms against 36 ms a frame at 320x240) and no MSAA. -->
    <quality shadowsize="1024" offsamples="0"/>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>

  <worldbody>
    <light name="katana_sun" pos="0.4 -0.4 1.8" dir="-0.2 0.2 -1" directional="true" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <!-- The base plate lies in z = 0 of this body; the shoulder (joint 2 axis) is 201.5 mm above it. -->
    <body name="base" childclass="katana">
      <inertial pos="0 0 0.04" mass="1.4" diaginertia="0.004 0.004 0.004"/>
      <geom class="visual" type="cylinder" size="0.07 0.04" pos="0 0 0.04"/>
      <geom class="collision" type="cylinder" size="0.07 0.04" pos="0 0 0.04"/>

      <body name="link1" pos="0 0 0">
        <joint name="joint1" axis="0 0 1" range="0.116064 6.154904" ref="0"/>
        <inertial pos="0 0 0.13" mass="1.0" diaginertia="0.004 0.004 0.00125"/>
        <geom class="visual_accent" type="cylinder" size="0.05 0.07" pos="0 0 0.13"/>
        <geom class="collision" type="cylinder" size="0.05 0.07" pos="0 0 0.13"/>

        <!-- Shoulder: joint 2 anchor on the joint-1 axis, 201.5 mm above the base plate. -->
        <body name="link2" pos="0 0 0.2015" gravcomp="1">
          <joint name="joint2" axis="0 1 0" range="-0.274889 2.168572" ref="1.570796"/>
          <inertial pos="0 0 0.095" mass="0.8" diaginertia="0.00265 0.00265 0.00049"/>
          <geom class="visual" fromto="0 0 0 0 0 0.19" size="0.035"/>
          <geom class="collision" fromto="0 0 0.03 0 0 0.16" size="0.03"/>

          <!-- Elbow: L1 = 190.0 mm. -->
          <body name="link3" pos="0 0 0.19" gravcomp="1">
            <joint name="joint3" axis="0 1 0" range="0.919789 5.283112" ref="3.141593"/>
            <inertial pos="0 0 0.07" mass="0.8" diaginertia="0.00153 0.00153 0.00049"/>
            <geom class="visual_accent" fromto="0 0 0 0 0 0.139" size="0.032"/>
            <geom class="collision" fromto="0 0 0.03 0 0 0.11" size="0.028"/>

            <!-- Wrist pitch: L2 = 139.0 mm. Axis -y so that theta4 enters as (pi - theta4). -->
            <body name="link4" pos="0 0 0.139" gravcomp="1">
              <joint name="joint4" axis="0 -1 0" range="1.108284 5.122541" ref="3.141593"/>
              <inertial pos="0 0 0.05" mass="0.45" diaginertia="0.0006 0.0006 0.0003"/>
              <geom class="visual" fromto="0 0 0 0 0 0.1" size="0.03"/>
              <geom class="collision" fromto="0 0 0.035 0 0 0.09" size="0.027"/>

              <!-- Wrist roll about the last link's axis. -->
              <body name="link5" pos="0 0 0.11" gravcomp="1">
                <joint name="joint5" class="wrist" axis="0 0 1" range="0.148353 6.117379" ref="3.141593"/>
                <inertial pos="0 0 0.04" mass="0.25" diaginertia="0.0003 0.0003 0.0002"/>
                <geom class="visual_accent" type="box" size="0.025 0.045 0.03" pos="0 0 0.03"/>
                <geom class="collision" type="box" size="0.024 0.044 0.028" pos="0 0 0.03"/>

                <!-- Fingers: slide along the gripper's y axis, q = gap from the centre line to the pad face [m];
                     0 closed, 0.06 open (12 cm between the pads). Pads centred on the tcp, L3 + L4 = 313.3 mm
                     from the wrist-pitch axis. -->
                <body name="finger_left" pos="0 0 0" gravcomp="1">
                  <joint name="finger_left" class="finger" axis="0 1 0"/>
                  <inertial pos="0 0.008 0.16" mass="0.025" diaginertia="2e-5 2e-5 2e-6"/>
                  <geom class="visual" type="box" size="0.012 0.004 0.08" pos="0 0.008 0.14"/>
                  <geom class="finger_collision" size="0.012 0.004 0.06" pos="0 0.008 0.12"/>
                  <geom name="pad_left" class="pad" size="0.012 0.0035 0.018" pos="0 0.0035 0.2033"/>
                </body>
                <body name="finger_right" pos="0 0 0" gravcomp="1">
                  <joint name="finger_right" class="finger" axis="0 -1 0"/>
                  <inertial pos="0 -0.008 0.16" mass="0.025" diaginertia="2e-5 2e-5 2e-6"/>
                  <geom class="visual" type="box" size="0.012 0.004 0.08" pos="0 -0.008 0.14"/>
                  <geom class="finger_collision" size="0.012 0.004 0.06" pos="0 -0.008 0.12"/>
                  <geom name="pad_right" class="pad" size="0.012 0.0035 0.018" pos="0 -0.0035 0.2033"/>
                </body>
                <!-- Tool centre point: between the finger pads, L3 + L4 = 313.3 mm from joint 4. -->
                <site name="tcp" pos="0 0 0.2033" size="0.006" rgba="1 0 0 1" group="4"/>
                <!-- Wrist camera: on the hand's +x side, 5 cm off the roll axis, looking between the fingers
                     past the tool centre point (fovy 75 deg, wide, as eye-in-hand cameras are). -->
                <camera name="wrist" pos="0.05 0 0.04" xyaxes="0 1 0 0.9701 0 0.2425" fovy="75"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="base" body2="link1"/>
    <exclude body1="link1" body2="link2"/>
    <exclude body1="link2" body2="link3"/>
    <exclude body1="link3" body2="link4"/>
    <exclude body1="link4" body2="link5"/>
    <exclude body1="link5" body2="finger_left"/>
    <exclude body1="link5" body2="finger_right"/>
    <exclude body1="finger_left" body2="finger_right"/>
  </contact>

  <tendon>
    <fixed name="gripper">
      <joint joint="finger_left" coef="0.5"/>
      <joint joint="finger_right" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="finger_mirror" joint1="finger_left" joint2="finger_right" solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </equality>

  <actuator>
    <position name="joint1" class="katana" joint="joint1"/>
    <position name="joint2" class="katana" joint="joint2"/>
    <position name="joint3" class="katana" joint="joint3"/>
    <position name="joint4" class="katana" joint="joint4" kp="250" kv="10" forcerange="-20 20"/>
    <position name="joint5" class="wrist" joint="joint5"/>
    <!-- Gripper: ctrl is the commanded per-finger gap [m]; the force cap sets the grip (20 N a finger). -->
    <position name="gripper" class="katana" tendon="gripper" kp="1500" kv="20" ctrlrange="0 0.06" inheritrange="0"
              forcerange="-40 40"/>
  </actuator>

  <keyframe>
    <!-- Ready posture: gripper horizontal, tcp 0.50 m in front of the base axis and 0.25 m above the base plate, fingers 8 cm apart. -->
    <key name="home" qpos="3.141593 0.997028 1.218779 2.215807 3.141593 0.04 0.04" ctrl="3.141593 0.997028 1.218779 2.215807 3.141593 0.04"/>
  </keyframe>
</mujoco>
