<!--
kinefit_humanoid: the default kinefit model, an adult of 1.75 m and 75 kg, for MuJoCo 2.2.2.

Frames and rest pose
  World: z up, x forward (anterior), y to the body's left; the right side is at y < 0.
  qpos0 is the rest pose: upright, arms hanging at the sides with the palms toward the thighs
  (forearm in neutral rotation, thumbs forward), legs straight, feet flat and parallel, soles at
  z = 0. No body has a quat/euler: every body frame is parallel to the world frame at rest, so a
  hinge about x is ab/adduction, lateral bending or in/eversion, about y flexion/extension, about z
  axial rotation. Each body's origin is the centre of the joint that moves it.
  The hinges of a body are declared flexion (y) first, then ab/adduction (x), then axial
  rotation (z); MuJoCo composes them intrinsically in that order, R = Ry(a) Rx(b) Rz(c).
  The wrist is the exception the rest pose forces: with the palm facing the thigh, flexion of the
  wrist is about x and radial/ulnar deviation about y (flexion is still declared first).
  Note: with this order the middle hinge (x) is at gimbal lock when it reaches +-90 deg; at the
  shoulder that is arm abduction of 90 deg (the "tpose" key), where shoulder flexion and shoulder
  rotation both spin the arm about its own long axis.

Sign conventions (positive angle = the motion in the joint's name)
  <side>_flexion      y hinges: forward/upward swing of the distal segment (knee: backward; toes:
                      toward the sole); negative = extension.
  ankle_*_dorsiflexion  toes up; negative = plantarflexion.
  hip_*_adduction     thigh toward the midline; negative = abduction.
  shoulder_*_abduction  arm away from the midline; negative = adduction (across the body when flexed).
  hip_*_rotation, shoulder_*_rotation  internal rotation; negative = external rotation.
  forearm_*_pronation pronation from the neutral (thumb-forward) rest; negative = supination.
  wrist_*_radial_deviation  toward the thumb; negative = ulnar deviation.
  subtalar_*_inversion  sole toward the midline; negative = eversion.
  clavicle_*_elevation  lateral end up; negative = depression.
  clavicle_*_protraction  lateral end forward; negative = retraction.
  lumbar/thorax/neck/head: *_flexion forward, *_bending toward the body's left (+y), *_rotation
  turning the front toward the body's left (+y); negative = the other way.
  Mirroring y -> -y keeps y axes and flips the x and z components of every _l axis with respect
  to its _r twin, which keeps the anatomical meaning of the sign on both sides.

Proportions: D. A. Winter, Biomechanics and Motor Control of Human Movement (4th ed., 2009),
  fig. 4.1 (segment lengths as fractions of height H, after Drillis & Contini), H = 1.75 m:
  hip joint 0.530H = 0.9275, knee 0.285H = 0.49875, ankle 0.039H = 0.06825 (barefoot), shoulder 0.818H =
  1.4315, chin 0.870H = 1.5225, eye 0.936H = 1.638, vertex 1.0H = 1.75; upper arm 0.186H =
  0.3255, forearm 0.146H = 0.2555, hand 0.108H = 0.189, foot length 0.152H = 0.266.
  Winter's widths 0.259H (shoulders, 0.453 m) and 0.191H (hips, 0.334 m) are outer breadths of
  the body; the joint centres sit one segment radius inside them: glenohumeral centres at
  y = +-0.185 (0.37 m apart; plus the 0.042 m upper-arm radius gives 0.454 m = 0.259H), hip joint
  centres at y = +-0.085 (0.17 m apart, adult hip-joint-centre separation; plus the 0.062 m thigh
  radius gives 0.294 m, the collision thighs are kept slim so the hanging hands stay clear).
  Shoes: the model stands in shoes, as subjects in a lab and in video do. Heights above the floor
  keep Winter's values from the knee up; the ankle is 0.110 above the shoe's sole, Winter's 0.068
  plus the shoe and the higher ankle of pose estimators (the Pose2Sim static trial's ankle
  keypoints are 0.119 up), so the shank is 0.38875 (Winter 0.4305). Heel and toe sites sit on the
  shoe, 0.045 and 0.030 above the sole, where markers and 2D detectors put them. Together they
  give the ankle-to-heel drop of shod data (65 mm); a barefoot ankle under shoe markers (23 mm)
  pitches an unscaled fit's foot to its limits (docs/decisions/2026-12-18-feet.md).
Masses: Winter table 4.1 (Dempster) fractions of 75 kg: hand 0.006, forearm 0.016, upper arm
  0.028, foot 0.0145 (foot + toes), leg 0.0465, thigh 0.100, head and neck 0.081, thorax 0.216
  (0.6 kg of it given to the clavicles), abdomen 0.139 (lumbar body), pelvis 0.142. Centres of
  mass of the long bones at Winter's proximal fractions (upper arm 0.436, forearm 0.430, thigh and
  leg 0.433), transverse inertia m (k L)^2 with Winter's radii of gyration k (upper arm 0.322,
  forearm 0.303, thigh 0.323, leg 0.302), axial inertia of a cylinder; trunk, head, hand and foot
  inertias of boxes/ellipsoids of their outer size.
-->
<mujoco model="kinefit_humanoid">
  <compiler angle="radian" autolimits="true" inertiafromgeom="auto"/>
  <!-- njmax sizes MuJoCo's constraint arrays, one of them njmax^2 doubles: 2500 made mj_makeData
       zero 50 MB (0.1 s). kinefit runs kinematics and collision only, never the constraint
       solver, so a small njmax costs nothing and nconmax keeps room for many contacts. -->
  <size nconmax="500" njmax="500"/>

  <default>
    <joint type="hinge" limited="true" armature="0.01" damping="1"/>
    <geom contype="1" conaffinity="1" condim="3" friction="1 0.005 0.0001" rgba="0.75 0.62 0.52 1"/>
    <site type="sphere" size="0.012" group="3" rgba="0.9 0.1 0.1 1"/>
  </default>

  <worldbody>
    <!-- pelvis: origin at the midpoint of the hip joint centres -->
    <body name="pelvis" pos="0 0 0.9275">
      <freejoint name="root"/>
      <inertial pos="-0.02 0 0.04" mass="10.65" diaginertia="0.1086 0.0643 0.1154"/>
      <geom name="pelvis_geom" type="capsule" fromto="-0.01 -0.05 0.0425 -0.01 0.05 0.0425" size="0.085"/>
      <site name="pelvis" pos="0 0 0"/>

      <!-- Spine ranges: AAOS (Greene & Heckman 1994) thoracolumbar totals flexion 80, extension 25,
           lateral bending 35 and rotation 45 deg to each side, split between the lumbar (L5/S1)
           and thoracic (T12/L1) hinges in the proportions of White & Panjabi's segmental motions
           (Clinical Biomechanics of the Spine, 2nd ed. 1990): lumbar 50/15/15/10, thoracic
           30/10/20/35 (flexion/extension/bending/rotation). -->
      <body name="lumbar" pos="-0.03 0 0.09">
        <joint name="lumbar_flexion" axis="0 1 0" range="-0.26180 0.87266"/>   <!-- -15 .. 50 deg -->
        <joint name="lumbar_bending" axis="-1 0 0" range="-0.26180 0.26180"/>  <!-- -15 .. 15 deg -->
        <joint name="lumbar_rotation" axis="0 0 1" range="-0.17453 0.17453"/>  <!-- -10 .. 10 deg -->
        <inertial pos="0.02 0 0.09" mass="10.425" diaginertia="0.0962 0.0629 0.1028"/>
        <geom name="lumbar_geom" type="capsule" fromto="0.03 -0.04 0.0825 0.03 0.04 0.0825" size="0.09"/>
        <!-- spine: halfway between the pelvis and thorax sites (world z 1.1795) -->
        <site name="spine" pos="0.03 0 0.162"/>

        <body name="thorax" pos="0 0 0.18">
          <joint name="thorax_flexion" axis="0 1 0" range="-0.17453 0.52360"/>   <!-- -10 .. 30 deg -->
          <joint name="thorax_bending" axis="-1 0 0" range="-0.34907 0.34907"/>  <!-- -20 .. 20 deg -->
          <joint name="thorax_rotation" axis="0 0 1" range="-0.61087 0.61087"/>  <!-- -35 .. 35 deg -->
          <inertial pos="0.02 0 0.1125" mass="15.6" diaginertia="0.2118 0.1577 0.1799"/>
          <geom name="thorax_geom" type="capsule" fromto="0.02 -0.02 0.1125 0.02 0.02 0.1125" size="0.11"/>
          <!-- thorax: midpoint of the glenohumeral centres, base of the neck (world z 1.4315) -->
          <site name="thorax" pos="0.03 0 0.234"/>

          <!-- Cervical ranges: AAOS cervical totals flexion 45, extension 45, lateral bending 45,
               rotation 60 deg. The head hinges take the occipito-atlantal share (White & Panjabi:
               about 25 deg flexion-extension, 5 deg lateral bending, no axial rotation); the neck
               hinges (C7/T1) take the rest, including all the axial rotation (C1/C2). -->
          <body name="neck" pos="0 0 0.27">
            <joint name="neck_flexion" axis="0 1 0" range="-0.52360 0.61087"/>    <!-- -30 .. 35 deg -->
            <joint name="neck_bending" axis="-1 0 0" range="-0.69813 0.69813"/>   <!-- -40 .. 40 deg -->
            <joint name="neck_rotation" axis="0 0 1" range="-1.04720 1.04720"/>   <!-- -60 .. 60 deg -->
            <inertial pos="0.01 0 0.062" mass="1.075" diaginertia="0.00205 0.00205 0.00134"/>
            <geom name="neck_geom" type="capsule" fromto="0 0 0.01 0.02 0 0.1225" size="0.05"/>
            <!-- neck: top of the neck (C1), the head's pivot -->
            <site name="neck" pos="0.02 0 0.1225"/>

            <body name="head" pos="0.02 0 0.1225">
              <joint name="head_flexion" axis="0 1 0" range="-0.26180 0.17453"/>  <!-- -15 .. 10 deg -->
              <joint name="head_bending" axis="-1 0 0" range="-0.08727 0.08727"/> <!-- -5 .. 5 deg -->
              <inertial pos="0.02 0 0.05" mass="5.0" diaginertia="0.0193 0.0232 0.0161"/>
              <geom name="head_geom" type="capsule" fromto="0.045 0 0.01 0.01 0 0.075" size="0.085"/>
              <site name="head_top" pos="0.01 0 0.16"/>
              <site name="nose" pos="0.115 0 0.005"/>
              <site name="eye_r" pos="0.085 -0.032 0.048"/>
              <site name="eye_l" pos="0.085 0.032 0.048"/>
              <site name="ear_r" pos="0.005 -0.072 0.025"/>
              <site name="ear_l" pos="0.005 0.072 0.025"/>
            </body>
          </body>

          <!-- Clavicle (sternoclavicular joint) ranges: Neumann, Kinesiology of the Musculoskeletal
               System (2nd ed. 2010), ch. 5: elevation 45, depression 10, protraction and retraction
               15 deg (Neumann gives 15-20). -->
          <body name="clavicle_r" pos="0.05 -0.025 0.2225">
            <joint name="clavicle_r_elevation" axis="-1 0 0" range="-0.17453 0.78540"/>  <!-- -10 .. 45 deg -->
            <joint name="clavicle_r_protraction" axis="0 0 1" range="-0.26180 0.26180"/> <!-- -15 .. 15 deg -->
            <inertial pos="-0.01 -0.08 0.006" mass="0.3" diaginertia="0.00064 0.00006 0.00064"/>
            <geom name="clavicle_r_geom" type="capsule" fromto="-0.005 -0.04 0.003 -0.017 -0.136 0.01" size="0.02"/>

            <!-- Shoulder ranges: AAOS flexion 180, extension 60, abduction 180, internal rotation 70,
                 external rotation 90 deg; adduction 45 deg = AAOS horizontal adduction 135 minus
                 90 (with this hinge order adduction after flexion is cross-body adduction). -->
            <body name="upperarm_r" pos="-0.02 -0.16 0.0115">
              <joint name="shoulder_r_flexion" axis="0 -1 0" range="-1.04720 3.14159"/>  <!-- -60 .. 180 deg -->
              <joint name="shoulder_r_abduction" axis="-1 0 0" range="-0.78540 3.14159"/> <!-- -45 .. 180 deg -->
              <joint name="shoulder_r_rotation" axis="0 0 1" range="-1.57080 1.22173"/>  <!-- -90 .. 70 deg -->
              <inertial pos="0 0 -0.1419" mass="2.1" diaginertia="0.02307 0.02307 0.00213"/>
              <geom name="upperarm_r_geom" type="capsule" fromto="0 0 0 0 0 -0.29" size="0.042"/>
              <site name="shoulder_r" pos="0 0 0"/>

              <!-- Elbow and forearm: AAOS elbow flexion 150, forearm pronation 80 and supination 80 deg
                   from neutral; 5 deg of hyperextension as commonly measured in healthy adults
                   (Soucie et al. 2011, Haemophilia 17:500). -->
              <body name="forearm_r" pos="0 0 -0.3255">
                <joint name="elbow_r_flexion" axis="0 -1 0" range="-0.08727 2.61799"/>    <!-- -5 .. 150 deg -->
                <joint name="forearm_r_pronation" axis="0 0 1" range="-1.39626 1.39626"/> <!-- -80 .. 80 deg -->
                <inertial pos="0 0 -0.1099" mass="1.2" diaginertia="0.00719 0.00719 0.000735"/>
                <geom name="forearm_r_geom" type="capsule" fromto="0 0 -0.02 0 0 -0.235" size="0.033"/>
                <site name="elbow_r" pos="0 0 0"/>

                <!-- Wrist: AAOS flexion 80, extension 70, radial deviation 20, ulnar deviation 30 deg. -->
                <body name="hand_r" pos="0 0 -0.2555">
                  <joint name="wrist_r_flexion" axis="1 0 0" range="-1.22173 1.39626"/>          <!-- -70 .. 80 deg -->
                  <joint name="wrist_r_radial_deviation" axis="0 -1 0" range="-0.52360 0.34907"/> <!-- -30 .. 20 deg -->
                  <inertial pos="0 0 -0.07" mass="0.45" diaginertia="0.00137 0.00161 0.000305"/>
                  <!-- A capsule, not a flat box: MuJoCo 2.2.2 reports half the true depth for two boxes
                       face to face (measured: 11 mm of overlap gave dist -5.5 mm), so the hands, which
                       meet often, would be under-checked and give the contact terms a wrong slope. -->
                  <geom name="hand_r_geom" type="capsule" fromto="0 0 -0.035 0 0 -0.164" size="0.025"/>
                  <site name="wrist_r" pos="0 0 0"/>
                  <site name="hand_r" pos="0 0 -0.05"/>
                  <site name="finger_r" pos="0 0 -0.189"/>
                </body>
              </body>
            </body>
          </body>

          <body name="clavicle_l" pos="0.05 0.025 0.2225">
            <joint name="clavicle_l_elevation" axis="1 0 0" range="-0.17453 0.78540"/>    <!-- -10 .. 45 deg -->
            <joint name="clavicle_l_protraction" axis="0 0 -1" range="-0.26180 0.26180"/> <!-- -15 .. 15 deg -->
            <inertial pos="-0.01 0.08 0.006" mass="0.3" diaginertia="0.00064 0.00006 0.00064"/>
            <geom name="clavicle_l_geom" type="capsule" fromto="-0.005 0.04 0.003 -0.017 0.136 0.01" size="0.02"/>

            <body name="upperarm_l" pos="-0.02 0.16 0.0115">
              <joint name="shoulder_l_flexion" axis="0 -1 0" range="-1.04720 3.14159"/>  <!-- -60 .. 180 deg -->
              <joint name="shoulder_l_abduction" axis="1 0 0" range="-0.78540 3.14159"/> <!-- -45 .. 180 deg -->
              <joint name="shoulder_l_rotation" axis="0 0 -1" range="-1.57080 1.22173"/> <!-- -90 .. 70 deg -->
              <inertial pos="0 0 -0.1419" mass="2.1" diaginertia="0.02307 0.02307 0.00213"/>
              <geom name="upperarm_l_geom" type="capsule" fromto="0 0 0 0 0 -0.29" size="0.042"/>
              <site name="shoulder_l" pos="0 0 0"/>

              <body name="forearm_l" pos="0 0 -0.3255">
                <joint name="elbow_l_flexion" axis="0 -1 0" range="-0.08727 2.61799"/>     <!-- -5 .. 150 deg -->
                <joint name="forearm_l_pronation" axis="0 0 -1" range="-1.39626 1.39626"/> <!-- -80 .. 80 deg -->
                <inertial pos="0 0 -0.1099" mass="1.2" diaginertia="0.00719 0.00719 0.000735"/>
                <geom name="forearm_l_geom" type="capsule" fromto="0 0 -0.02 0 0 -0.235" size="0.033"/>
                <site name="elbow_l" pos="0 0 0"/>

                <body name="hand_l" pos="0 0 -0.2555">
                  <joint name="wrist_l_flexion" axis="-1 0 0" range="-1.22173 1.39626"/>         <!-- -70 .. 80 deg -->
                  <joint name="wrist_l_radial_deviation" axis="0 -1 0" range="-0.52360 0.34907"/> <!-- -30 .. 20 deg -->
                  <inertial pos="0 0 -0.07" mass="0.45" diaginertia="0.00137 0.00161 0.000305"/>
                  <geom name="hand_l_geom" type="capsule" fromto="0 0 -0.035 0 0 -0.164" size="0.025"/>
                  <site name="wrist_l" pos="0 0 0"/>
                  <site name="hand_l" pos="0 0 -0.05"/>
                  <site name="finger_l" pos="0 0 -0.189"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Hip: AAOS flexion 120, extension 30, abduction 45, adduction 30, internal and external
           rotation 45 deg. Knee: AAOS flexion 135 deg, 5 deg hyperextension (Soucie et al. 2011).
           Ankle: AAOS dorsiflexion 20, plantarflexion 50 deg. Subtalar: AAOS inversion 35,
           eversion 15 deg (whole hindfoot/midfoot, the model's only in/eversion hinge).
           Toes: AAOS first MTP flexion 45, extension 70 deg. -->
      <body name="thigh_r" pos="0 -0.085 0">
        <joint name="hip_r_flexion" axis="0 -1 0" range="-0.52360 2.09440"/>   <!-- -30 .. 120 deg -->
        <joint name="hip_r_adduction" axis="1 0 0" range="-0.78540 0.52360"/>  <!-- -45 .. 30 deg -->
        <joint name="hip_r_rotation" axis="0 0 1" range="-0.78540 0.78540"/>   <!-- -45 .. 45 deg -->
        <inertial pos="0 0 -0.18565" mass="7.5" diaginertia="0.1438 0.1438 0.0211"/>
        <geom name="thigh_r_geom" type="capsule" fromto="0 0 0 0 0 -0.40" size="0.062"/>
        <site name="hip_r" pos="0 0 0"/>

        <body name="shank_r" pos="0 0 -0.42875">
          <joint name="knee_r_flexion" axis="0 1 0" range="-0.08727 2.35619"/>  <!-- -5 .. 135 deg -->
          <inertial pos="0 0 -0.16833" mass="3.4875" diaginertia="0.04807 0.04807 0.00436"/>
          <geom name="shank_r_geom" type="capsule" fromto="0 0 -0.02 0 0 -0.39" size="0.045"/>  <!-- down to the shoe: 46 mm below the ankle -->
          <site name="knee_r" pos="0 0 0"/>

          <body name="foot_r" pos="0 0 -0.38875">
            <joint name="ankle_r_dorsiflexion" axis="0 -1 0" range="-0.87266 0.34907"/>  <!-- -50 .. 20 deg -->
            <joint name="subtalar_r_inversion" axis="1 0 0" range="-0.26180 0.61087"/>   <!-- -15 .. 35 deg -->
            <!-- the talus's share of the foot's mass, at the ankle centre -->
            <inertial pos="0 0 0" mass="0.1" diaginertia="0.000016 0.000016 0.000016"/>
            <site name="ankle_r" pos="0 0 0"/>

            <!-- sole_r: welded to the foot, origin on the sole under the ankle centre. Its offset is
                 the ankle's height above the sole, which scaling sets with the foot_r factor apart
                 from the foot's length and breadth (the sole_r factor). Capsules and a sphere,
                 no box: their contacts agree between MuJoCo 2.2.2 and 3.x. -->
            <body name="sole_r" pos="0 0 -0.110">
              <inertial pos="0.0503 0 0.0709" mass="0.85" diaginertia="0.00083 0.00281 0.00313"/>
              <geom name="heel_r_geom" type="sphere" pos="-0.027 0 0.028" size="0.028"/>
              <geom name="sole_r_medial_geom" type="capsule" fromto="0 0.015 0.022 0.125 0.03 0.022" size="0.022"/>
              <geom name="sole_r_lateral_geom" type="capsule" fromto="0 -0.02 0.022 0.115 -0.035 0.022" size="0.022"/>
              <!-- heel and toe points at shoe height, where 2D detectors and shoe markers put them -->
              <site name="heel_r" pos="-0.055 0 0.045"/>

              <!-- toes: origin on the metatarsophalangeal line, 0.02 m above the sole -->
              <body name="toes_r" pos="0.131 0 0.02">
                <joint name="toes_r_flexion" axis="0 1 0" range="-1.22173 0.78540" stiffness="10" springref="0"/>  <!-- -70 .. 45 deg -->
                <inertial pos="0.035 0 -0.008" mass="0.1375" diaginertia="0.000102 0.0000645 0.000152"/>
                <geom name="toe_r_geom" type="capsule" fromto="0.064 0.02 -0.008 0.024 -0.04 -0.008" size="0.012"/>
                <site name="big_toe_r" pos="0.08 0.025 0.01"/>
                <site name="small_toe_r" pos="0.034 -0.045 0.01"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="thigh_l" pos="0 0.085 0">
        <joint name="hip_l_flexion" axis="0 -1 0" range="-0.52360 2.09440"/>   <!-- -30 .. 120 deg -->
        <joint name="hip_l_adduction" axis="-1 0 0" range="-0.78540 0.52360"/> <!-- -45 .. 30 deg -->
        <joint name="hip_l_rotation" axis="0 0 -1" range="-0.78540 0.78540"/>  <!-- -45 .. 45 deg -->
        <inertial pos="0 0 -0.18565" mass="7.5" diaginertia="0.1438 0.1438 0.0211"/>
        <geom name="thigh_l_geom" type="capsule" fromto="0 0 0 0 0 -0.40" size="0.062"/>
        <site name="hip_l" pos="0 0 0"/>

        <body name="shank_l" pos="0 0 -0.42875">
          <joint name="knee_l_flexion" axis="0 1 0" range="-0.08727 2.35619"/>  <!-- -5 .. 135 deg -->
          <inertial pos="0 0 -0.16833" mass="3.4875" diaginertia="0.04807 0.04807 0.00436"/>
          <geom name="shank_l_geom" type="capsule" fromto="0 0 -0.02 0 0 -0.39" size="0.045"/>  <!-- down to the shoe: 46 mm below the ankle -->
          <site name="knee_l" pos="0 0 0"/>

          <body name="foot_l" pos="0 0 -0.38875">
            <joint name="ankle_l_dorsiflexion" axis="0 -1 0" range="-0.87266 0.34907"/>  <!-- -50 .. 20 deg -->
            <joint name="subtalar_l_inversion" axis="-1 0 0" range="-0.26180 0.61087"/>  <!-- -15 .. 35 deg -->
            <!-- the talus's share of the foot's mass, at the ankle centre -->
            <inertial pos="0 0 0" mass="0.1" diaginertia="0.000016 0.000016 0.000016"/>
            <site name="ankle_l" pos="0 0 0"/>

            <!-- sole_l: welded to the foot, origin on the sole under the ankle centre. Its offset is
                 the ankle's height above the sole, which scaling sets with the foot_l factor apart
                 from the foot's length and breadth (the sole_l factor). Capsules and a sphere,
                 no box: their contacts agree between MuJoCo 2.2.2 and 3.x. -->
            <body name="sole_l" pos="0 0 -0.110">
              <inertial pos="0.0503 0 0.0709" mass="0.85" diaginertia="0.00083 0.00281 0.00313"/>
              <geom name="heel_l_geom" type="sphere" pos="-0.027 0 0.028" size="0.028"/>
              <geom name="sole_l_medial_geom" type="capsule" fromto="0 -0.015 0.022 0.125 -0.03 0.022" size="0.022"/>
              <geom name="sole_l_lateral_geom" type="capsule" fromto="0 0.02 0.022 0.115 0.035 0.022" size="0.022"/>
              <!-- heel and toe points at shoe height, where 2D detectors and shoe markers put them -->
              <site name="heel_l" pos="-0.055 0 0.045"/>

              <!-- toes: origin on the metatarsophalangeal line, 0.02 m above the sole -->
              <body name="toes_l" pos="0.131 0 0.02">
                <joint name="toes_l_flexion" axis="0 1 0" range="-1.22173 0.78540" stiffness="10" springref="0"/>  <!-- -70 .. 45 deg -->
                <inertial pos="0.035 0 -0.008" mass="0.1375" diaginertia="0.000102 0.0000645 0.000152"/>
                <geom name="toe_l_geom" type="capsule" fromto="0.064 -0.02 -0.008 0.024 0.04 -0.008" size="0.012"/>
                <site name="big_toe_l" pos="0.08 -0.025 0.01"/>
                <site name="small_toe_l" pos="0.034 0.045 0.01"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Pairs that overlap or touch by design around a joint: every parent-child pair (written out
       so that they stay excluded whatever the filterparent flag), plus lumbar-thigh (the thigh
       folds against the lower abdomen at the groin in deep hip flexion, e.g. squatting),
       shank-sole (the welded sole is the foot's geometry, around the ankle like the foot) and
       neck-clavicle (siblings meeting at the base of the neck when shrugging and side-bending).
       Every other pair collides: arms against trunk, head and neck, thigh against thigh, etc.
       At rest the closest non-excluded pairs are forearm-thigh (5 mm), thorax-upperarm (13 mm),
       pelvis-forearm (17 mm), hand-thigh (25 mm) and thigh-thigh (46 mm). -->
  <contact>
    <exclude body1="pelvis" body2="lumbar"/>
    <exclude body1="lumbar" body2="thorax"/>
    <exclude body1="thorax" body2="neck"/>
    <exclude body1="neck" body2="head"/>
    <exclude body1="thorax" body2="clavicle_r"/>
    <exclude body1="thorax" body2="clavicle_l"/>
    <exclude body1="neck" body2="clavicle_r"/>
    <exclude body1="neck" body2="clavicle_l"/>
    <exclude body1="clavicle_r" body2="upperarm_r"/>
    <exclude body1="clavicle_l" body2="upperarm_l"/>
    <exclude body1="upperarm_r" body2="forearm_r"/>
    <exclude body1="upperarm_l" body2="forearm_l"/>
    <exclude body1="forearm_r" body2="hand_r"/>
    <exclude body1="forearm_l" body2="hand_l"/>
    <exclude body1="pelvis" body2="thigh_r"/>
    <exclude body1="pelvis" body2="thigh_l"/>
    <exclude body1="lumbar" body2="thigh_r"/>
    <exclude body1="lumbar" body2="thigh_l"/>
    <exclude body1="thigh_r" body2="shank_r"/>
    <exclude body1="thigh_l" body2="shank_l"/>
    <exclude body1="shank_r" body2="foot_r"/>
    <exclude body1="shank_l" body2="foot_l"/>
    <exclude body1="foot_r" body2="sole_r"/>
    <exclude body1="foot_l" body2="sole_l"/>
    <exclude body1="shank_r" body2="sole_r"/>
    <exclude body1="shank_l" body2="sole_l"/>
    <exclude body1="sole_r" body2="toes_r"/>
    <exclude body1="sole_l" body2="toes_l"/>
  </contact>

  <!-- qpos layout (nq = 50): 0-2 root position, 3-6 root quaternion (w x y z), then the hinges in
       tree order: 7-9 lumbar, 10-12 thorax, 13-15 neck, 16-17 head, 18-19 clavicle_r,
       20-22 shoulder_r, 23-24 elbow_r/forearm_r, 25-26 wrist_r, 27-28 clavicle_l, 29-31 shoulder_l,
       32-33 elbow_l/forearm_l, 34-35 wrist_l, 36-38 hip_r, 39 knee_r, 40-41 ankle_r/subtalar_r,
       42 toes_r, 43-45 hip_l, 46 knee_l, 47-48 ankle_l/subtalar_l, 49 toes_l. -->
  <keyframe>
    <key name="rest" qpos="0 0 0.9275 1 0 0 0
                           0 0 0  0 0 0  0 0 0  0 0
                           0 0  0 0 0  0 0  0 0
                           0 0  0 0 0  0 0  0 0
                           0 0 0  0  0 0  0
                           0 0 0  0  0 0  0"/>
    <!-- tpose: both shoulders abducted 90 deg (palms down); this is the shoulder's gimbal lock -->
    <key name="tpose" qpos="0 0 0.9275 1 0 0 0
                            0 0 0  0 0 0  0 0 0  0 0
                            0 0  0 1.5707963267948966 0  0 0  0 0
                            0 0  0 1.5707963267948966 0  0 0  0 0
                            0 0 0  0  0 0  0
                            0 0 0  0  0 0  0"/>
  </keyframe>
</mujoco>
