<!--
kinefit_scene: the humanoid on a floor, for contact checks and offscreen rendering.
In MuJoCo 2.2.2 <include> pastes the children of the included file's <mujoco> root here (its
model name is dropped); humanoid.xml already holds <compiler>, <size>, <default>, <contact> and
<keyframe>, so this file adds only sections the humanoid does not have, plus one more <asset> and
<worldbody> (those sections merge). The floor has a 1 mm margin so that the heel and toe geoms,
which touch z = 0 exactly at rest, are reported as contacts with distance ~0 despite rounding.
-->
<mujoco model="kinefit_scene">
  <include file="humanoid.xml"/>

  <statistic center="0 0 0.9" extent="2"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <material name="floor_material" rgba="0.55 0.6 0.65 1" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="key_light" directional="true" pos="0 0 4" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <geom name="floor" type="plane" pos="0 0 0" size="0 0 0.05" material="floor_material" margin="0.001"/>
  </worldbody>
</mujoco>
