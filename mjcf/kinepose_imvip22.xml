<!--
  KinePose IMVIP22 kinematic chain (Gildea et al., IMVIP 2022) as an MJCF humanoid.
  GENERATED from mjcf/kinepose_imvip22_chain.csv by tools/make_kinepose_imvip22_mjcf.py; do not edit by hand.
  Regenerate from the repository root with:  python3 tools/make_kinepose_imvip22_mjcf.py

  Bodies are named after the chain's joints; each body frame is the joint's rest frame.
  Hinges are declared z, y, x so that R_world = R_world_parent * R_rel_rest * Rz * Ry * Rx
  (the chain's Cardan convention); each hinge range is the joint's range of motion [rad].
  Sites mark the joint centres and share the body names (names are unique per object type).
-->
<mujoco model="kinepose_imvip22">
  <compiler angle="radian" autolimits="false" inertiafromgeom="true"/>

  <worldbody>
    <body name="Pelvis" pos="0 0 0" quat="1 0 0 0">
      <freejoint name="root"/>
      <site name="Pelvis" pos="0 0 0" size="0.01"/>
      <geom name="Pelvis_to_HipR_geom" type="capsule" fromto="0 0 0 0 -0.08 0" size="0.05"/>
      <geom name="Pelvis_to_HipL_geom" type="capsule" fromto="0 0 0 0 0.08 0" size="0.05"/>
      <geom name="Pelvis_to_SpineLow_geom" type="capsule" fromto="0 0 0 0 0 0.15" size="0.09"/>
      <body name="HipR" pos="0 -0.08 0" quat="0.5 0.5 0.5 0.5">
        <joint name="HipR_z" type="hinge" axis="0 0 1" limited="true" range="-0.3 0.3"/>
        <joint name="HipR_y" type="hinge" axis="0 1 0" limited="true" range="-0.6 0.6"/>
        <joint name="HipR_x" type="hinge" axis="1 0 0" limited="true" range="-2.16 0.59"/>
        <site name="HipR" pos="0 0 0" size="0.01"/>
        <geom name="HipR_to_KneeR_geom" type="capsule" fromto="0 0 0 0 -0.432 0" size="0.055"/>
        <body name="KneeR" pos="0 -0.432 0" quat="0.5 -0.5 -0.5 -0.5">
          <joint name="KneeR_y" type="hinge" axis="0 1 0" limited="true" range="0 2.4"/>
          <site name="KneeR" pos="0 0 0" size="0.01"/>
          <geom name="KneeR_to_AnkleR_geom" type="capsule" fromto="0 0 0 0 0 -0.433" size="0.05"/>
          <body name="AnkleR" pos="0 0 -0.433" quat="0.5 -0.5 -0.5 -0.5">
            <site name="AnkleR" pos="0 0 0" size="0.01"/>
            <geom name="AnkleR_geom" type="sphere" pos="0 0 0" size="0.045"/>
          </body>
        </body>
      </body>
      <body name="HipL" pos="0 0.08 0" quat="0.5 0.5 0.5 0.5">
        <joint name="HipL_z" type="hinge" axis="0 0 1" limited="true" range="-0.3 0.3"/>
        <joint name="HipL_y" type="hinge" axis="0 1 0" limited="true" range="-0.6 0.6"/>
        <joint name="HipL_x" type="hinge" axis="1 0 0" limited="true" range="-2.16 0.59"/>
        <site name="HipL" pos="0 0 0" size="0.01"/>
        <geom name="HipL_to_KneeL_geom" type="capsule" fromto="0 0 0 0 -0.432 0" size="0.055"/>
        <body name="KneeL" pos="0 -0.432 0" quat="0.5 -0.5 -0.5 -0.5">
          <joint name="KneeL_y" type="hinge" axis="0 1 0" limited="true" range="0 2.4"/>
          <site name="KneeL" pos="0 0 0" size="0.01"/>
          <geom name="KneeL_to_AnkleL_geom" type="capsule" fromto="0 0 0 0 0 -0.433" size="0.05"/>
          <body name="AnkleL" pos="0 0 -0.433" quat="0.5 -0.5 -0.5 -0.5">
            <site name="AnkleL" pos="0 0 0" size="0.01"/>
            <geom name="AnkleL_geom" type="sphere" pos="0 0 0" size="0.045"/>
          </body>
        </body>
      </body>
      <body name="SpineLow" pos="0 0 0.15" quat="0.7071067811865476 0 0 -0.7071067811865475">
        <joint name="SpineLow_z" type="hinge" axis="0 0 1" limited="true" range="-0.05 0.05"/>
        <joint name="SpineLow_y" type="hinge" axis="0 1 0" limited="true" range="-0.05 0.05"/>
        <joint name="SpineLow_x" type="hinge" axis="1 0 0" limited="true" range="-0.05 0.05"/>
        <site name="SpineLow" pos="0 0 0" size="0.01"/>
        <geom name="SpineLow_to_SpineUp_geom" type="capsule" fromto="0 0 0 0 0 0.15631000000000003" size="0.09"/>
        <body name="SpineUp" pos="0 0 0.15631000000000003" quat="1 0 0 0">
          <joint name="SpineUp_z" type="hinge" axis="0 0 1" limited="true" range="-0.05 0.05"/>
          <joint name="SpineUp_y" type="hinge" axis="0 1 0" limited="true" range="-0.05 0.05"/>
          <joint name="SpineUp_x" type="hinge" axis="1 0 0" limited="true" range="-0.05 0.05"/>
          <site name="SpineUp" pos="0 0 0" size="0.01"/>
          <geom name="SpineUp_to_Neck_geom" type="capsule" fromto="0 0 0 0 0 0.30631" size="0.09"/>
          <geom name="SpineUp_to_ClavicleL_geom" type="capsule" fromto="0 0 0 -0.04 0 0.20168999999999998" size="0.04"/>
          <geom name="SpineUp_to_ClavicleR_geom" type="capsule" fromto="0 0 0 0.04 0 0.19368999999999997" size="0.04"/>
          <body name="Neck" pos="0 0 0.30631" quat="1 0 0 0">
            <joint name="Neck_y" type="hinge" axis="0 1 0" limited="true" range="-0.5 0.5"/>
            <joint name="Neck_x" type="hinge" axis="1 0 0" limited="true" range="-0.5 0.5"/>
            <site name="Neck" pos="0 0 0" size="0.01"/>
            <geom name="Neck_to_Head_geom" type="capsule" fromto="0 0 0 0 0 0.10461999999999994" size="0.05"/>
            <body name="Head" pos="0 0 0.10461999999999994" quat="1 0 0 0">
              <site name="Head" pos="0 0 0" size="0.01"/>
              <geom name="Head_geom" type="sphere" pos="0 0 0" size="0.1"/>
            </body>
          </body>
          <body name="ClavicleL" pos="-0.04 0 0.20168999999999998" quat="0 0 0.7071067811865476 0.7071067811865475">
            <joint name="ClavicleL_z" type="hinge" axis="0 0 1" limited="true" range="-0.2 0.2"/>
            <joint name="ClavicleL_y" type="hinge" axis="0 1 0" limited="true" range="-0.2 0.2"/>
            <site name="ClavicleL" pos="0 0 0" size="0.01"/>
            <geom name="ClavicleL_to_ShoulderL_geom" type="capsule" fromto="0 0 0 0.13999999999999999 0 0" size="0.035"/>
            <body name="ShoulderL" pos="0.13999999999999999 0 0" quat="1 0 0 0">
              <joint name="ShoulderL_z" type="hinge" axis="0 0 1" limited="true" range="-0.5 1.6"/>
              <joint name="ShoulderL_y" type="hinge" axis="0 1 0" limited="true" range="-0.2 2.8"/>
              <joint name="ShoulderL_x" type="hinge" axis="1 0 0" limited="true" range="-2.8 0.5"/>
              <site name="ShoulderL" pos="0 0 0" size="0.01"/>
              <geom name="ShoulderL_to_ElbowL_geom" type="capsule" fromto="0 0 0 0 -0.28800000000000003 0" size="0.04"/>
              <body name="ElbowL" pos="0 -0.28800000000000003 0" quat="1 0 0 0">
                <joint name="ElbowL_z" type="hinge" axis="0 0 1" limited="true" range="-2.5 0"/>
                <site name="ElbowL" pos="0 0 0" size="0.01"/>
                <geom name="ElbowL_to_WristL_geom" type="capsule" fromto="0 0 0 0 -0.26 0" size="0.035"/>
                <body name="WristL" pos="0 -0.26 0" quat="0.5 -0.5 -0.5 -0.5">
                  <site name="WristL" pos="0 0 0" size="0.01"/>
                  <geom name="WristL_geom" type="sphere" pos="0 0 0" size="0.04"/>
                </body>
              </body>
            </body>
          </body>
          <body name="ClavicleR" pos="0.04 0 0.19368999999999997" quat="0 0 0.7071067811865476 0.7071067811865475">
            <joint name="ClavicleR_z" type="hinge" axis="0 0 1" limited="true" range="-0.2 0.2"/>
            <joint name="ClavicleR_y" type="hinge" axis="0 1 0" limited="true" range="-0.2 0.2"/>
            <site name="ClavicleR" pos="0 0 0" size="0.01"/>
            <geom name="ClavicleR_to_ShoulderR_geom" type="capsule" fromto="0 0 0 -0.13999999999999999 0 0" size="0.035"/>
            <body name="ShoulderR" pos="-0.13999999999999999 0 0" quat="1 0 0 0">
              <joint name="ShoulderR_z" type="hinge" axis="0 0 1" limited="true" range="-1.6 0.5"/>
              <joint name="ShoulderR_y" type="hinge" axis="0 1 0" limited="true" range="-2.8 0.2"/>
              <joint name="ShoulderR_x" type="hinge" axis="1 0 0" limited="true" range="-2.8 0.5"/>
              <site name="ShoulderR" pos="0 0 0" size="0.01"/>
              <geom name="ShoulderR_to_ElbowR_geom" type="capsule" fromto="0 0 0 0 -0.28 0" size="0.04"/>
              <body name="ElbowR" pos="0 -0.28 0" quat="1 0 0 0">
                <joint name="ElbowR_z" type="hinge" axis="0 0 1" limited="true" range="0 2.5"/>
                <site name="ElbowR" pos="0 0 0" size="0.01"/>
                <geom name="ElbowR_to_WristR_geom" type="capsule" fromto="0 0 0 0 -0.26 0" size="0.035"/>
                <body name="WristR" pos="0 -0.26 0" quat="0.5 -0.5 -0.5 -0.5">
                  <site name="WristR" pos="0 0 0" size="0.01"/>
                  <geom name="WristR_geom" type="sphere" pos="0 0 0" size="0.04"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!--
  Contact exclusions: body pairs whose geoms overlap in the rest pose and that MuJoCo's
  parent-child filter (applied to weld bodies: a body without joints counts as its
  parent) does not already skip.
    Pelvis / SpineUp: Pelvis_to_SpineLow_geom and SpineUp_to_Neck_geom overlap by 23.7 mm
  -->
  <contact>
    <exclude body1="Pelvis" body2="SpineUp"/>
  </contact>

  <keyframe>
    <key name="rest" qpos="0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
