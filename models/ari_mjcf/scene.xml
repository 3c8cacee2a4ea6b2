<!-- ARI on a floor, with fixed lights and named observer cameras for videos. -->
<mujoco model="ari scene">
  <include file="ari.xml"/>

  <statistic center="-0.2 0 0.8" extent="1.8"/>

  <visual>
    <headlight diffuse="0.4 0.4 0.4" ambient="0.25 0.25 0.25" specular="0 0 0"/>
    <global azimuth="150" elevation="-15" offwidth="1920" offheight="1080"/>
    <quality shadowsize="4096"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.85 0.88 0.92" rgb2="0.55 0.6 0.68" width="512" height="3072"/>
    <texture type="2d" name="floor" builtin="checker" mark="edge" rgb1="0.62 0.6 0.57" rgb2="0.55 0.53 0.5"
             markrgb="0.45 0.44 0.42" width="300" height="300"/>
    <material name="floor" texture="floor" texuniform="true" texrepeat="2 2" reflectance="0.05"/>
  </asset>

  <worldbody>
    <light name="key" pos="1.5 -1.5 3.5" dir="-0.4 0.4 -1" directional="false" castshadow="true" diffuse="0.7 0.7 0.7"/>
    <light name="fill" pos="-2 2 3" dir="0.5 -0.5 -1" castshadow="false" diffuse="0.35 0.35 0.35"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <!-- Observer cameras, all following the robot (trackcom): a three-quarter front view aimed at
         (-0.2, 0, 0.8), ARI's mid-torso, a straight front view (for gestures), and a side view. -->
    <camera name="front_three_quarter" mode="trackcom" pos="2.0 -1.5 1.45" xyaxes="0.563 0.826 0 -0.196 0.134 0.971"/>
    <camera name="front" mode="trackcom" pos="2.2 0 1.15" xyaxes="0 1 0 -0.1 0 1"/>
    <camera name="side" mode="trackcom" pos="-0.2 -2.6 0.9" xyaxes="1 0 0 0 0.038 0.999"/>
  </worldbody>
</mujoco>
