<?xml version="1.0" encoding="UTF-8"?>
<!-- OpenPose BODY_25 layout (OpenPose's output order). Names follow h36m17; the aliases are
     OpenPose's own names (also Pose2Sim's marker names, which call MidHip "Hip") and COCO-style
     ones. OpenPose's Neck is the base of the neck between the shoulders, which is the default
     humanoid's thorax site; its MidHip is the pelvis. Eyes and ears are optional: Pose2Sim's
     skeletons do not report them, so its TRC files lack those markers. The ears' midpoint is a
     virtual head centre for the imvip22 chain, which has no face sites. -->
<layout name="body25">
  <keypoint name="nose"/>
  <keypoint name="thorax" alias="Neck"/>
  <keypoint name="shoulder_r" alias="RShoulder right_shoulder"/>
  <keypoint name="elbow_r" alias="RElbow right_elbow"/>
  <keypoint name="wrist_r" alias="RWrist right_wrist"/>
  <keypoint name="shoulder_l" alias="LShoulder left_shoulder"/>
  <keypoint name="elbow_l" alias="LElbow left_elbow"/>
  <keypoint name="wrist_l" alias="LWrist left_wrist"/>
  <keypoint name="pelvis" alias="MidHip Hip mid_hip"/>
  <keypoint name="hip_r" alias="RHip right_hip"/>
  <keypoint name="knee_r" alias="RKnee right_knee"/>
  <keypoint name="ankle_r" alias="RAnkle right_ankle"/>
  <keypoint name="hip_l" alias="LHip left_hip"/>
  <keypoint name="knee_l" alias="LKnee left_knee"/>
  <keypoint name="ankle_l" alias="LAnkle left_ankle"/>
  <keypoint name="eye_r" alias="REye right_eye" optional="true"/>
  <keypoint name="eye_l" alias="LEye left_eye" optional="true"/>
  <keypoint name="ear_r" alias="REar right_ear" optional="true"/>
  <keypoint name="ear_l" alias="LEar left_ear" optional="true"/>
  <keypoint name="big_toe_l" alias="LBigToe left_big_toe"/>
  <keypoint name="small_toe_l" alias="LSmallToe left_small_toe"/>
  <keypoint name="heel_l" alias="LHeel left_heel"/>
  <keypoint name="big_toe_r" alias="RBigToe right_big_toe"/>
  <keypoint name="small_toe_r" alias="RSmallToe right_small_toe"/>
  <keypoint name="heel_r" alias="RHeel right_heel"/>

  <virtual name="head_center" mean="ear_l ear_r"/>  <!-- index 25 -->

  <!-- Links as coco17's, plus the feet: ankle -> heel turns the foot body, heel -> big toe its
       pitch and heading (with the toes), small toe -> big toe its roll. OpenPose's Neck is, by
       its training data, the shoulder midpoint: mapped (first-frame alignment, `inspect`) but
       linked nowhere, for the reason given in coco17.xml (it follows a shrug, the thorax site
       does not). -->
  <mapping model="kinefit_humanoid" root="pelvis">
    <site keypoint="nose" site="nose"/>
    <site keypoint="thorax" site="thorax"/>
    <site keypoint="shoulder_r" site="shoulder_r"/>
    <site keypoint="elbow_r" site="elbow_r"/>
    <site keypoint="wrist_r" site="wrist_r"/>
    <site keypoint="shoulder_l" site="shoulder_l"/>
    <site keypoint="elbow_l" site="elbow_l"/>
    <site keypoint="wrist_l" site="wrist_l"/>
    <site keypoint="pelvis" site="pelvis"/>
    <site keypoint="hip_r" site="hip_r"/>
    <site keypoint="knee_r" site="knee_r"/>
    <site keypoint="ankle_r" site="ankle_r"/>
    <site keypoint="hip_l" site="hip_l"/>
    <site keypoint="knee_l" site="knee_l"/>
    <site keypoint="ankle_l" site="ankle_l"/>
    <site keypoint="eye_r" site="eye_r"/>
    <site keypoint="eye_l" site="eye_l"/>
    <site keypoint="ear_r" site="ear_r"/>
    <site keypoint="ear_l" site="ear_l"/>
    <site keypoint="big_toe_l" site="big_toe_l"/>
    <site keypoint="small_toe_l" site="small_toe_l"/>
    <site keypoint="heel_l" site="heel_l"/>
    <site keypoint="big_toe_r" site="big_toe_r"/>
    <site keypoint="small_toe_r" site="small_toe_r"/>
    <site keypoint="heel_r" site="heel_r"/>

    <local from="pelvis" to="hip_r"/>
    <local from="hip_r" to="knee_r"/>
    <local from="knee_r" to="ankle_r"/>
    <local from="ankle_r" to="heel_r"/>
    <local from="heel_r" to="big_toe_r"/>
    <local from="small_toe_r" to="big_toe_r"/>
    <local from="pelvis" to="hip_l"/>
    <local from="hip_l" to="knee_l"/>
    <local from="knee_l" to="ankle_l"/>
    <local from="ankle_l" to="heel_l"/>
    <local from="heel_l" to="big_toe_l"/>
    <local from="small_toe_l" to="big_toe_l"/>
    <local from="shoulder_r" to="shoulder_l"/>
    <local from="shoulder_l" to="nose"/>
    <local from="shoulder_r" to="nose"/>
    <local from="ear_r" to="ear_l"/>
    <local from="ear_r" to="nose"/>
    <local from="ear_l" to="nose"/>
    <local from="shoulder_l" to="elbow_l"/>
    <local from="elbow_l" to="wrist_l"/>
    <local from="shoulder_r" to="elbow_r"/>
    <local from="elbow_r" to="wrist_r"/>

    <global from="pelvis" to="nose"/>
    <global from="pelvis" to="shoulder_l"/>
    <global from="pelvis" to="shoulder_r"/>
    <global from="pelvis" to="elbow_l"/>
    <global from="pelvis" to="elbow_r"/>
    <global from="pelvis" to="wrist_l"/>
    <global from="pelvis" to="wrist_r"/>
  </mapping>

  <!-- As coco17's imvip22 mapping: no face or foot sites on the chain, so nose, eyes, ears, toes
       and heels stay unmapped, and the ears' midpoint stands for its Head joint; OpenPose's Neck
       is mapped to the chain's Neck joint but, 11 cm above the chain's shoulders, linked
       nowhere. -->
  <mapping model="kinepose_imvip22" root="pelvis">
    <site keypoint="thorax" site="Neck"/>
    <site keypoint="shoulder_r" site="ShoulderR"/>
    <site keypoint="elbow_r" site="ElbowR"/>
    <site keypoint="wrist_r" site="WristR"/>
    <site keypoint="shoulder_l" site="ShoulderL"/>
    <site keypoint="elbow_l" site="ElbowL"/>
    <site keypoint="wrist_l" site="WristL"/>
    <site keypoint="pelvis" site="Pelvis"/>
    <site keypoint="hip_r" site="HipR"/>
    <site keypoint="knee_r" site="KneeR"/>
    <site keypoint="ankle_r" site="AnkleR"/>
    <site keypoint="hip_l" site="HipL"/>
    <site keypoint="knee_l" site="KneeL"/>
    <site keypoint="ankle_l" site="AnkleL"/>
    <site keypoint="head_center" site="Head"/>

    <local from="pelvis" to="hip_r"/>
    <local from="hip_r" to="knee_r"/>
    <local from="knee_r" to="ankle_r"/>
    <local from="pelvis" to="hip_l"/>
    <local from="hip_l" to="knee_l"/>
    <local from="knee_l" to="ankle_l"/>
    <local from="shoulder_l" to="head_center"/>
    <local from="shoulder_r" to="head_center"/>
    <local from="shoulder_l" to="elbow_l"/>
    <local from="elbow_l" to="wrist_l"/>
    <local from="shoulder_r" to="elbow_r"/>
    <local from="elbow_r" to="wrist_r"/>
    <local from="shoulder_l" to="shoulder_r"/>

    <global from="pelvis" to="head_center"/>
    <global from="pelvis" to="shoulder_l"/>
    <global from="pelvis" to="shoulder_r"/>
    <global from="pelvis" to="elbow_l"/>
    <global from="pelvis" to="elbow_r"/>
    <global from="pelvis" to="wrist_l"/>
    <global from="pelvis" to="wrist_r"/>
  </mapping>
</layout>
