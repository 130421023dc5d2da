<?xml version="1.0" encoding="UTF-8"?>
<!-- Pose2Sim's BODY_25B skeleton as its TRC files name the markers (RHip ... LWrist, no MidHip),
     for the humanoid. Names follow body25.xml; the pelvis, which BODY_25B does not report, is the
     hips' midpoint. BODY_25B's Head (the top of the head) has no site on the humanoid and stays
     unmapped. Links are body25's without the ears. -->
<layout name="body25b">
  <keypoint name="hip_r" alias="RHip right_hip"/>
  <keypoint name="knee_r" alias="RKnee right_knee"/>
  <keypoint name="ankle_r" alias="RAnkle right_ankle"/>
  <keypoint name="big_toe_r" alias="RBigToe right_big_toe"/>
  <keypoint name="small_toe_r" alias="RSmallToe right_small_toe"/>
  <keypoint name="heel_r" alias="RHeel right_heel"/>
  <keypoint name="hip_l" alias="LHip left_hip"/>
  <keypoint name="knee_l" alias="LKnee left_knee"/>
  <keypoint name="ankle_l" alias="LAnkle left_ankle"/>
  <keypoint name="big_toe_l" alias="LBigToe left_big_toe"/>
  <keypoint name="small_toe_l" alias="LSmallToe left_small_toe"/>
  <keypoint name="heel_l" alias="LHeel left_heel"/>
  <keypoint name="thorax" alias="Neck"/>
  <keypoint name="head_top" alias="Head"/>
  <keypoint name="nose" alias="Nose"/>
  <keypoint name="shoulder_r" alias="RShoulder right_shoulder"/>
  <keypoint name="elbow_r" alias="RElbow right_elbow"/>
  <keypoint name="wrist_r" alias="RWrist right_wrist"/>
  <keypoint name="shoulder_l" alias="LShoulder left_shoulder"/>
  <keypoint name="elbow_l" alias="LElbow left_elbow"/>
  <keypoint name="wrist_l" alias="LWrist left_wrist"/>

  <virtual name="pelvis" mean="hip_l hip_r"/>  <!-- index 21 -->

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
</layout>
