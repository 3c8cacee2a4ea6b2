<!--
  PAL Robotics ARI v1 (differential base, 2-DoF head, two 4-DoF arms, 1-DoF hands), written for the
  ARI twin from the figures of ARI's public robot description (see README.md for every number's source).
  The robot alone: no floor, no lights. scene.xml adds them.
  Frames: body pos/euler are the vendor's joint origins (xyz, rpy); eulerseq="XYZ" makes MJCF's euler
  the URDF's fixed-axis roll-pitch-yaw. Inertials are the vendor's link masses, COMs and inertias.
-->
<mujoco model="ari">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true" inertiafromgeom="false" meshdir="assets"/>

  <!-- 500 Hz physics. autoreset off: a diverged state stays for inspection; sim raises SimulationDiverged. -->
  <option timestep="0.002" integrator="implicitfast">
    <flag autoreset="disable"/>
  </option>

  <default>
    <default class="ari">
      <joint armature="0.01"/>
      <site group="4" size="0.01" rgba="1 0.2 0.2 1"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0" density="0" material="white"/>
        <default class="visual_arm">
          <geom material="dark_grey"/>
        </default>
      </default>
      <!-- Collision geoms touch the world (contype 1 meets the floor's conaffinity 1). Of ARI's own parts,
           only those the real robot can bring together touch each other, through bit 2: forearms and hands
           (contype 3) meet the torso and head (conaffinity 2) and each other (hand-hand, hand-forearm,
           forearm-forearm); shoulders and upper arms, always beside the torso, touch only the world. A hand
           does not meet its own forearm (excluded below). -->
      <default class="collision">
        <geom group="3" contype="1" conaffinity="0" rgba="0.3 0.6 0.9 0.4"/>
        <default class="torso_collision">
          <geom conaffinity="2"/>
        </default>
        <default class="limb_collision">
          <geom contype="3" conaffinity="2"/>
        </default>
        <!-- The tyre's crown: a 1 cm wide contact band, so that a wheel turning in place does not
             scrub (a full-width cylinder touches at both rims and resists every turn). -->
        <default class="wheel_collision">
          <geom type="cylinder" size="0.125 0.005" friction="1.0 0.005 0.0001" condim="3" priority="1"/>
        </default>
        <!-- The vendor's casters have a rolling joint only; a frictionless contact stands in for
             the swivel, so the base turns without scrubbing the casters sideways. priority="1" makes the
             geoms' own condim and friction win over the floor's. -->
        <default class="caster_collision">
          <geom type="sphere" size="0.045" condim="1" priority="1"/>
        </default>
      </default>
      <default class="wheel">
        <joint axis="0 0 -1" armature="0.001" damping="0.01"/>
        <!-- kv from models/ari_v1.py WHEEL_VELOCITY_GAIN_NM_S; ctrl and torque from the vendor's limits. -->
        <velocity kv="60" ctrlrange="-8 8" forcerange="-6 6"/>
      </default>
      <default class="caster">
        <joint axis="0 0 -1" armature="0.0001" damping="0.001"/>
      </default>
      <!-- Position servos: kp = I w^2, kv = 2 zeta w I (models/ari_v1.py SERVOS, README.md). -->
      <!-- I [kg m^2] = joint-space inertia at home (links + armature); w = 2 pi 15 Hz, zeta = 1. -->
      <default class="head_pan">  <!-- I 0.009: kp = 0.009 * 94.25^2, kv = 2 * 94.25 * 0.009 -->
        <joint armature="0.005" actuatorfrcrange="-3.4 3.4"/>
        <position kp="79.94" kv="1.697" inheritrange="1"/>
      </default>
      <default class="head_tilt">  <!-- I 0.017 -->
        <joint axis="0 0 -1" armature="0.005" actuatorfrcrange="-3.26 3.26"/>
        <position kp="151.0" kv="3.204" inheritrange="1"/>
      </default>
      <default class="shoulder">  <!-- arm joints 1, 2; I 0.123 -->
        <joint actuatorfrcrange="-10 10"/>
        <position kp="1092.6" kv="23.19" inheritrange="1"/>
      </default>
      <default class="upper_arm">  <!-- arm joint 3; I 0.017 -->
        <joint actuatorfrcrange="-5 5"/>
        <position kp="151.0" kv="3.204" inheritrange="1"/>
      </default>
      <default class="elbow">  <!-- arm joint 4; I 0.040 -->
        <joint actuatorfrcrange="-5 5"/>
        <position kp="355.3" kv="7.540" inheritrange="1"/>
      </default>
      <default class="hand">  <!-- I 0.002; w = 2 pi 10 Hz -->
        <joint armature="0.001" actuatorfrcrange="-4 4"/>
        <position kp="7.896" kv="0.2513" inheritrange="1"/>
      </default>
      <!-- Underactuated fingers: not actuated, coupled 1:1 to the hand joint by equality constraints. -->
      <!-- Finger limits and couplings stiffer than MuJoCo's default (20 ms): a fast hand then leaves no
           finger past its range. The finger boxes are collision geoms of the limbs (bit 2, see above). -->
      <default class="finger">
        <joint armature="0.0001" damping="0.01" solreflimit="0.004 1" solimplimit="0.99 0.999 0.001"/>
        <geom type="box" material="dark_grey" contype="3" conaffinity="2"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="white" rgba="0.94 0.94 0.93 1" specular="0.3" shininess="0.4"/>
    <material name="dark_grey" rgba="0.22 0.23 0.25 1" specular="0.2"/>
    <material name="black" rgba="0.03 0.03 0.04 1" specular="0.6" shininess="0.8"/>
    <material name="screen" rgba="0.05 0.12 0.2 1" specular="0.8" shininess="0.9" emission="0.15"/>
    <material name="eye" rgba="0.55 0.85 1 1" emission="0.8"/>
    <material name="rubber" rgba="0.08 0.08 0.08 1"/>
    <mesh name="body_shell" file="body_shell.obj"/>
  </asset>

  <worldbody>
    <body name="base_footprint" childclass="ari">
      <freejoint name="base_footprint_free_joint"/>
      <site name="base_footprint"/>
      <!-- base_footprint_joint: base_link 0.125 m above the floor frame. -->
      <body name="base_link" pos="0 0 0.125">
        <inertial pos="-0.18664 -0.0032701 0.2776" mass="43.407"
                  fullinertia="0.71785 0.74432 0.45635 -7.1158e-05 0.054913 -9.0871e-06"/>
        <geom class="visual" type="mesh" mesh="body_shell"/>
        <!-- Chest touchscreen and its bezel, on the shell's front bulge at z 0.95..1.05 (section x max -0.069). -->
        <geom class="visual" type="box" pos="-0.078 0 0.99" size="0.008 0.115 0.075" material="black"/>
        <geom class="visual" type="box" pos="-0.071 0 0.99" size="0.002 0.105 0.065" material="screen"/>
        <!-- A dark neck collar under the head. -->
        <geom class="visual" type="cylinder" pos="-0.2255 0 1.205" size="0.07 0.015" material="dark_grey"/>
        <!-- Bounding boxes of pairs of body sections (models/shell.py collision_boxes). -->
        <geom class="torso_collision" type="box" pos="-0.2200 0.0000 -0.0500" size="0.3790 0.2710 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2200 0.0000 0.0500" size="0.3790 0.2710 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2050 0.0000 0.1500" size="0.3540 0.2710 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1385 0.0010 0.2500" size="0.2635 0.1900 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1115 0.0000 0.3500" size="0.2065 0.1640 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1185 0.0000 0.4500" size="0.1785 0.1560 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1490 0.0000 0.5500" size="0.1680 0.1480 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1825 0.0000 0.6500" size="0.1555 0.1470 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2065 0.0000 0.7500" size="0.1315 0.1440 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2135 0.0000 0.8500" size="0.1045 0.1290 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.1975 0.0000 0.9500" size="0.1285 0.1400 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2025 0.0000 1.0500" size="0.1335 0.1660 0.0500"/>
        <geom class="torso_collision" type="box" pos="-0.2190 -0.0065 1.1500" size="0.1170 0.1845 0.0500"/>

        <body name="wheel_left_link" pos="0 0.22 0" euler="1.5707963267948966 0 0">
          <inertial pos="-5.88525464208667e-06 -7.00561297658359e-05 0.00222902971508132" mass="1.65651"
                    fullinertia="0.00630296404438488 0.00630218683572781 0.0111537170515009 1.03273612245952e-10 7.08413602420107e-07 5.36273874221441e-08"/>
          <joint name="wheel_left_joint" class="wheel"/>
          <geom class="visual" type="cylinder" size="0.125 0.024" material="rubber"/>
          <geom class="visual" type="cylinder" size="0.06 0.026" material="dark_grey"/>
          <geom name="wheel_left" class="wheel_collision"/>
        </body>
        <body name="wheel_right_link" pos="0 -0.22 0" euler="1.5707963267948966 0 0">
          <inertial pos="-5.88525464208667e-06 -7.00561297658359e-05 -0.00222902971508132" mass="1.65651"
                    fullinertia="0.00630296404438488 0.00630218683572781 0.0111537170515009 1.03273612245952e-10 -7.08413602420107e-07 -5.36273874221441e-08"/>
          <joint name="wheel_right_joint" class="wheel"/>
          <geom class="visual" type="cylinder" size="0.125 0.024" material="rubber"/>
          <geom class="visual" type="cylinder" size="0.06 0.026" material="dark_grey"/>
          <geom name="wheel_right" class="wheel_collision"/>
        </body>
        <!-- Caster axles sit 0.08 m below base_link, 0.045 m above the floor: caster radius 0.045 m. -->
        <body name="caster_left_link" pos="-0.455 0.1025 -0.08" euler="1.5707963267948966 0 0">
          <inertial pos="-1.4445e-06 0.016213 0.00019766" mass="0.24242"
                    fullinertia="0.0002099 0.00020239 0.00025496 5.5806e-09 -6.9375e-11 2.6771e-09"/>
          <joint name="caster_left_joint" class="caster"/>
          <geom class="visual" type="sphere" size="0.045" material="rubber"/>
          <geom name="caster_left" class="caster_collision"/>
        </body>
        <body name="caster_right_link" pos="-0.455 -0.1025 -0.08" euler="1.5707963267948966 0 0">
          <inertial pos="1.4445e-06 0.016213 -0.00019766" mass="0.24242"
                    fullinertia="0.0002099 0.00020239 0.00025496 -5.5806e-09 -6.9375e-11 -2.6771e-09"/>
          <joint name="caster_right_joint" class="caster"/>
          <geom class="visual" type="sphere" size="0.045" material="rubber"/>
          <geom name="caster_right" class="caster_collision"/>
        </body>

        <!-- Torso fisheye: base_link (-0.1418, 0, 1.1956), pitched up 19 deg; optical frame z forward, y down. -->
        <body name="front_fisheye_camera_link" pos="-0.1418 0 1.1956" euler="0 -0.33161255787892263 0">
          <geom class="visual" type="cylinder" pos="0.004 0 0" euler="0 1.5707963267948966 0" size="0.018 0.006"
                material="black"/>
          <body name="front_fisheye_camera_optical_frame" euler="-1.5707963267948966 0 -1.5707963267948966">
            <site name="front_fisheye_camera"/>
          </body>
        </body>

        <!-- Head: pan (head_1_joint) then tilt (head_2_joint). head_2_link is y up, x forward. -->
        <body name="head_1_link" gravcomp="1" pos="-0.2255 0 1.1915">
          <inertial pos="0.011917 0.00089501 0.08" mass="0.35824"
                    fullinertia="0.00038949 0.0002826 0.00038119 -2.99e-07 -1.0058e-05 -1.3354e-09"/>
          <joint name="head_1_joint" range="-1.3089969389957472 1.3089969389957472" class="head_pan" axis="0 0 1"/>
          <geom class="visual" type="cylinder" pos="0.0175 0 0.1" size="0.058 0.045" material="dark_grey"/>
          <body name="head_2_link" gravcomp="1" pos="0.0425000000000001 0 0.093" euler="1.5707963267948966 0 0">
            <inertial pos="-0.00696564558843529 0.101996367574138 -0.0008447177604265" mass="0.87177"
                      fullinertia="0.00348124070979026 0.0023941695403699 0.00298511989538667 -0.000574703524917147 3.53158443864736e-08 2.1916879659837e-07"/>
            <joint name="head_2_joint" range="-0.2617993877991494 0.4363323129985824" class="head_tilt"/>
            <!-- Round head filling the link's extents x -0.150..0.119, y -0.028..0.224, z -0.095..0.095. -->
            <geom class="visual" type="ellipsoid" pos="-0.0155 0.098 0" size="0.1345 0.126 0.095"/>
            <geom class="visual" type="ellipsoid" pos="0.095 0.1 0" size="0.032 0.085 0.075" material="screen"/>
            <geom name="eye_left" class="visual" type="ellipsoid" pos="0.124 0.115 0.033" size="0.006 0.018 0.014"
                  material="eye"/>
            <geom name="eye_right" class="visual" type="ellipsoid" pos="0.124 0.115 -0.033" size="0.006 0.018 0.014"
                  material="eye"/>
            <geom class="torso_collision" type="ellipsoid" pos="-0.0155 0.098 0" size="0.1345 0.126 0.095"/>
            <body name="head_front_camera_link" gravcomp="1" pos="0.0633629998680001 0.181996035631448 0"
                  euler="-1.5707963267948966 0 0">
              <body name="head_front_camera_color_optical_frame" gravcomp="1" euler="-1.5707963267948966 0 -1.5707963267948966">
                <site name="head_front_camera"/>
                <!-- MuJoCo cameras look along -z with y up: the optical frame turned half a turn about x.
                     fovy = 2 atan(tan(80 deg / 2) * 960 / 1280). -->
                <camera name="head_front_camera" euler="3.141592653589793 0 0" fovy="64.3664"
                        resolution="1280 960"/>
              </body>
            </body>
          </body>
        </body>

        <!-- Left arm -->
        <body name="arm_left_base_link" gravcomp="1" pos="-0.219 0.097624 1.1111" euler="1.8325957145940461 0 -3.141592653589793">
          <inertial pos="0.010252 -2.0895e-06 -0.010085" mass="0.41717"
                    fullinertia="0.00020772 0.00033949 0.00046362 6.9296e-09 3.5124e-08 -5.2354e-09"/>
          <geom class="visual_arm" type="cylinder" pos="0.005 0 -0.01" size="0.05 0.012"/>
          <body name="arm_left_1_link" gravcomp="1">
            <inertial pos="-0.012773 -0.00044 0.083205" mass="0.730377"
                      fullinertia="0.000883728615044291 0.000710081638353236 0.000572003714116628 3.94329374493785e-06 9.80047375813158e-05 -3.01812335432792e-06"/>
            <joint name="arm_left_1_joint" range="-2.0943951023931953 2.0943951023931953" class="shoulder" axis="0 0 -1"/>
            <geom class="visual_arm" type="capsule" fromto="-0.008 0 0.045 -0.008 0 0.115" size="0.047"/>
            <geom class="collision" type="capsule" fromto="-0.008 0 0.045 -0.008 0 0.115" size="0.047"/>
            <body name="arm_left_2_link" gravcomp="1" pos="-0.001 0 0.1145" euler="1.5708 -1.309 1.5708">
              <inertial pos="0.0037554 0.0474088 0.01356828" mass="0.589191"
                        fullinertia="0.0006238 0.000514 0.0007757 -6.0701879e-06 9.3542493e-06 9.8910641e-05"/>
              <joint name="arm_left_2_joint" range="-0.08726646259971647 2.705260340591211" class="shoulder" axis="0 0 -1"/>
              <geom class="visual_arm" type="capsule" fromto="0.0025 0 0.0055 0.0025 0.075 0.0055" size="0.048"/>
              <geom class="collision" type="capsule" fromto="0.0025 0 0.0055 0.0025 0.075 0.0055" size="0.048"/>
              <body name="arm_left_3_link" gravcomp="1" pos="0.005 0.10157 0.001" euler="-1.5707963267948966 -0.7853981633974483 0">
                <inertial pos="-0.0054056 -0.0083079 0.06942" mass="0.465033"
                          fullinertia="0.0004078 0.0004135 0.0003238 5.2043217e-05 3.12599823e-05 2.6803484e-05"/>
                <joint name="arm_left_3_joint" range="-2.0943951023931953 2.0943951023931953" class="upper_arm" axis="0 0 -1"/>
                <geom class="visual_arm" type="capsule" fromto="-0.0075 -0.0075 0.05 -0.0075 -0.0075 0.095" size="0.05"/>
                <geom class="collision" type="capsule" fromto="-0.0075 -0.0075 0.05 -0.0075 -0.0075 0.095" size="0.05"/>
                <body name="arm_left_4_link" gravcomp="1" pos="-0.0042426 -0.0042426 0.1001" euler="-1.5707963267948966 0 -0.7853981633974483">
                  <inertial pos="0.0005502 -0.1185841 0.0184109" mass="0.595818"
                            fullinertia="0.00406585545706706 0.000334720111921714 0.00422931703883722 -0.000203216283995562 -8.35772941748004e-06 -0.00015724504214636"/>
                  <joint name="arm_left_4_joint" range="-0.08726646259971647 2.356194490192345" class="elbow" axis="0 0 -1"/>
                  <!-- Forearm and palm within the sided mesh extents x -0.101..0.045, y -0.421..0.045. -->
                  <geom class="visual_arm" type="capsule" fromto="0 0 0.01 0 -0.26 0.01" size="0.043"/>
                  <geom class="visual_arm" type="ellipsoid" pos="-0.015 -0.325 0.008" size="0.042 0.05 0.034"/>
                  <geom class="limb_collision" type="capsule" fromto="0 0 0.01 0 -0.3 0.01" size="0.043"/>
                  <body name="arm_left_tool_link" gravcomp="1" pos="0 -0.35231 0.0011086" euler="-1.5708 -0.2618 1.5708">
                    <site name="arm_left_tool"/>
                    <body name="hand_left_fingers_link" gravcomp="1" euler="3.1416 0 0">
                      <inertial pos="0 0 0" mass="0.05" diaginertia="0.001 0.001 0.001"/>
                      <joint name="hand_left_fingers_joint" range="0.0 1.3089969389957472" class="hand" axis="0 0 1"/>
                    </body>
                  </body>
                  <body name="hand_left_1_link" gravcomp="1" pos="0 -0.35231 0.0011086" euler="-1.5708 -0.2618 1.5708">
                    <inertial pos="-0.0194858087119051 -0.00284946290069976 -0.000289044791174375" mass="0.040072"
                              fullinertia="1.56769636746935e-06 4.6054803967178e-06 4.01623373583446e-06 2.22831013516217e-08 7.74537720537552e-09 2.08251121489226e-10"/>
                    <joint name="hand_left_virtual_1_joint" class="finger" axis="0 0 -1" range="0 1.35"/>
                    <geom class="finger" pos="-0.017 -0.0045 0" size="0.021 0.0125 0.033"/>
                    <body name="hand_left_2_link" gravcomp="1" pos="-0.037185 0.0001459 0">
                      <inertial pos="-0.0159508701186225 0.00214676466101674 0.000361575914240066" mass="0.026204"
                                fullinertia="9.15137557050205e-07 2.67374552400975e-06 2.38630247657937e-06 5.3927377524493e-07 -5.3325168061876e-09 -6.4411286354103e-10"/>
                      <joint name="hand_left_virtual_2_joint" class="finger" axis="0 0 -1" range="0 1.5708"/>
                      <geom class="finger" pos="-0.0195 0.001 0" size="0.0195 0.012 0.032"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>

        <!-- Right arm: the left arm mirrored in y, with the vendor's own origins and axis signs. -->
        <body name="arm_right_base_link" gravcomp="1" pos="-0.219 -0.097624 1.1111" euler="-1.8325957145940461 0 3.141592653589793">
          <inertial pos="0.010252 -2.0895e-06 -0.010085" mass="0.41717"
                    fullinertia="0.00020772 0.00033949 0.00046362 6.9296e-09 3.5124e-08 -5.2354e-09"/>
          <geom class="visual_arm" type="cylinder" pos="0.005 0 -0.01" size="0.05 0.012"/>
          <body name="arm_right_1_link" gravcomp="1">
            <inertial pos="-0.012773 0.00044 0.083205" mass="0.730377"
                      fullinertia="0.000883728615044291 0.000710081638353236 0.000572003714116628 -3.94329374493785e-06 9.80047375813158e-05 3.01812335432792e-06"/>
            <joint name="arm_right_1_joint" range="-2.0943951023931953 2.0943951023931953" class="shoulder" axis="0 0 1"/>
            <geom class="visual_arm" type="capsule" fromto="-0.008 0 0.045 -0.008 0 0.115" size="0.047"/>
            <geom class="collision" type="capsule" fromto="-0.008 0 0.045 -0.008 0 0.115" size="0.047"/>
            <body name="arm_right_2_link" gravcomp="1" pos="-0.001 0 0.1145" euler="1.5708 -1.8326 1.5708">
              <inertial pos="0.0037554 0.0474088 0.01356828" mass="0.589191"
                        fullinertia="0.0006238 0.000514 0.0007757 6.0701879e-06 9.3542493e-06 -9.8910641e-05"/>
              <joint name="arm_right_2_joint" range="-0.08726646259971647 2.705260340591211" class="shoulder" axis="0 0 1"/>
              <geom class="visual_arm" type="capsule" fromto="0.0025 0 0.0055 0.0025 -0.075 0.0055" size="0.048"/>
              <geom class="collision" type="capsule" fromto="0.0025 0 0.0055 0.0025 -0.075 0.0055" size="0.048"/>
              <body name="arm_right_3_link" gravcomp="1" pos="0.005 -0.10157 0.001" euler="1.5707963267948966 -0.7853981633974483 0">
                <inertial pos="-0.0054056 0.0083079 0.06942" mass="0.465033"
                          fullinertia="0.0004078 0.0004135 0.0003238 -5.2043217e-05 3.12599823e-05 -2.6803484e-05"/>
                <joint name="arm_right_3_joint" range="-2.0943951023931953 2.0943951023931953" class="upper_arm" axis="0 0 1"/>
                <geom class="visual_arm" type="capsule" fromto="-0.0075 0.0075 0.05 -0.0075 0.0075 0.095" size="0.05"/>
                <geom class="collision" type="capsule" fromto="-0.0075 0.0075 0.05 -0.0075 0.0075 0.095" size="0.05"/>
                <body name="arm_right_4_link" gravcomp="1" pos="-0.0042426 0.0042426 0.1001" euler="1.5707963267948966 0 0.7853981633974483">
                  <inertial pos="0.0005502 -0.1185841 0.0184109" mass="0.595818"
                            fullinertia="0.00406585545706706 0.000334720111921714 0.00422931703883722 -0.000203216283995562 -8.35772941748004e-06 -0.00015724504214636"/>
                  <joint name="arm_right_4_joint" range="-0.08726646259971647 2.356194490192345" class="elbow" axis="0 0 1"/>
                  <geom class="visual_arm" type="capsule" fromto="0 0 0.01 0 0.26 0.01" size="0.043"/>
                  <geom class="visual_arm" type="ellipsoid" pos="-0.015 0.325 0.008" size="0.042 0.05 0.034"/>
                  <geom class="limb_collision" type="capsule" fromto="0 0 0.01 0 0.3 0.01" size="0.043"/>
                  <body name="arm_right_tool_link" gravcomp="1" pos="0 0.35231 0.0011086" euler="1.5708 -0.2618 -1.5708">
                    <site name="arm_right_tool"/>
                    <body name="hand_right_fingers_link" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.05" diaginertia="0.001 0.001 0.001"/>
                      <joint name="hand_right_fingers_joint" range="0.0 1.3089969389957472" class="hand" axis="0 0 1"/>
                    </body>
                  </body>
                  <body name="hand_right_1_link" gravcomp="1" pos="0 0.35231 0.0011086" euler="1.5708 -0.2618 -1.5708">
                    <inertial pos="-0.0194858087119051 -0.00284946290069976 -0.000289044791174375" mass="0.040072"
                              fullinertia="1.56769636746935e-06 4.6054803967178e-06 4.01623373583446e-06 2.22831013516217e-08 7.74537720537552e-09 2.08251121489226e-10"/>
                    <joint name="hand_right_virtual_1_joint" class="finger" axis="0 0 1" range="0 1.35"/>
                    <geom class="finger" pos="-0.017 -0.0045 0" size="0.021 0.0125 0.033"/>
                    <body name="hand_right_2_link" gravcomp="1" pos="-0.037185 0.0001459 0">
                      <inertial pos="-0.0159508701186225 0.00214676466101674 0.000361575914240066" mass="0.026204"
                                fullinertia="9.15137557050205e-07 2.67374552400975e-06 2.38630247657937e-06 5.3927377524493e-07 -5.3325168061876e-09 -6.4411286354103e-10"/>
                      <joint name="hand_right_virtual_2_joint" class="finger" axis="0 0 1" range="0 1.5708"/>
                      <geom class="finger" pos="-0.0195 0.001 0" size="0.0195 0.012 0.032"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="arm_left_4_link" body2="hand_left_2_link"/>
    <exclude body1="arm_right_4_link" body2="hand_right_2_link"/>
  </contact>

  <equality>
    <joint name="hand_left_virtual_1_coupling" joint1="hand_left_virtual_1_joint" joint2="hand_left_fingers_joint"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
    <joint name="hand_left_virtual_2_coupling" joint1="hand_left_virtual_2_joint" joint2="hand_left_fingers_joint"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
    <joint name="hand_right_virtual_1_coupling" joint1="hand_right_virtual_1_joint" joint2="hand_right_fingers_joint"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
    <joint name="hand_right_virtual_2_coupling" joint1="hand_right_virtual_2_joint" joint2="hand_right_fingers_joint"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
  </equality>

  <actuator>
    <velocity name="wheel_left" joint="wheel_left_joint" class="wheel"/>
    <velocity name="wheel_right" joint="wheel_right_joint" class="wheel"/>
    <position name="head_1" joint="head_1_joint" class="head_pan"/>
    <position name="head_2" joint="head_2_joint" class="head_tilt"/>
    <position name="arm_left_1" joint="arm_left_1_joint" class="shoulder"/>
    <position name="arm_left_2" joint="arm_left_2_joint" class="shoulder"/>
    <position name="arm_left_3" joint="arm_left_3_joint" class="upper_arm"/>
    <position name="arm_left_4" joint="arm_left_4_joint" class="elbow"/>
    <position name="arm_right_1" joint="arm_right_1_joint" class="shoulder"/>
    <position name="arm_right_2" joint="arm_right_2_joint" class="shoulder"/>
    <position name="arm_right_3" joint="arm_right_3_joint" class="upper_arm"/>
    <position name="arm_right_4" joint="arm_right_4_joint" class="elbow"/>
    <position name="hand_left_fingers" joint="hand_left_fingers_joint" class="hand"/>
    <position name="hand_right_fingers" joint="hand_right_fingers_joint" class="hand"/>
  </actuator>

  <!-- home: the last point of PAL's start_ari motion. The base sits where it settles on a floor at z = 0
       (0.22 mm contact penetration, 0.06 deg nose-down pitch), so the robot holds the keyframe at once. -->
  <keyframe>
    <key name="home"
         qpos="0 0 -0.000222 0.99999985 0 -0.00055066 0
               0 0 0 0
               0 -0.0078
               -0.2005 0.0494 0.0385 0.4014 0 0 0
               -0.2007 0.0491 0.051 0.402 0 0 0"
         ctrl="0 0
               0 -0.0078
               -0.2005 0.0494 0.0385 0.4014
               -0.2007 0.0491 0.051 0.402
               0 0"/>
  </keyframe>

  <sensor>
    <jointpos name="wheel_left_joint_pos" joint="wheel_left_joint"/>
    <jointpos name="wheel_right_joint_pos" joint="wheel_right_joint"/>
    <jointvel name="wheel_left_joint_vel" joint="wheel_left_joint"/>
    <jointvel name="wheel_right_joint_vel" joint="wheel_right_joint"/>
    <jointpos name="head_1_joint_pos" joint="head_1_joint"/>
    <jointpos name="head_2_joint_pos" joint="head_2_joint"/>
    <jointpos name="arm_left_1_joint_pos" joint="arm_left_1_joint"/>
    <jointpos name="arm_left_2_joint_pos" joint="arm_left_2_joint"/>
    <jointpos name="arm_left_3_joint_pos" joint="arm_left_3_joint"/>
    <jointpos name="arm_left_4_joint_pos" joint="arm_left_4_joint"/>
    <jointpos name="arm_right_1_joint_pos" joint="arm_right_1_joint"/>
    <jointpos name="arm_right_2_joint_pos" joint="arm_right_2_joint"/>
    <jointpos name="arm_right_3_joint_pos" joint="arm_right_3_joint"/>
    <jointpos name="arm_right_4_joint_pos" joint="arm_right_4_joint"/>
    <jointpos name="hand_left_fingers_joint_pos" joint="hand_left_fingers_joint"/>
    <jointpos name="hand_right_fingers_joint_pos" joint="hand_right_fingers_joint"/>
    <jointvel name="head_1_joint_vel" joint="head_1_joint"/>
    <jointvel name="head_2_joint_vel" joint="head_2_joint"/>
    <jointvel name="arm_left_1_joint_vel" joint="arm_left_1_joint"/>
    <jointvel name="arm_left_2_joint_vel" joint="arm_left_2_joint"/>
    <jointvel name="arm_left_3_joint_vel" joint="arm_left_3_joint"/>
    <jointvel name="arm_left_4_joint_vel" joint="arm_left_4_joint"/>
    <jointvel name="arm_right_1_joint_vel" joint="arm_right_1_joint"/>
    <jointvel name="arm_right_2_joint_vel" joint="arm_right_2_joint"/>
    <jointvel name="arm_right_3_joint_vel" joint="arm_right_3_joint"/>
    <jointvel name="arm_right_4_joint_vel" joint="arm_right_4_joint"/>
    <jointvel name="hand_left_fingers_joint_vel" joint="hand_left_fingers_joint"/>
    <jointvel name="hand_right_fingers_joint_vel" joint="hand_right_fingers_joint"/>
  </sensor>
</mujoco>
