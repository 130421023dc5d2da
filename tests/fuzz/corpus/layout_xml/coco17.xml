<?xml version="1.0" encoding="UTF-8"?>
<!-- COCO 17-keypoint layout (COCO keypoint challenge order), as emitted by most 2D estimators
     lifted to 3D, MMPose/RTMPose, Detectron2, ViTPose and YOLO-pose. Names follow h36m17; the
     aliases are COCO's own names and the OpenPose / Pose2Sim marker names, so CSV headers and
     TRC markers written with either match. Eyes and ears are optional: Pose2Sim's skeletons do
     not report them, so its TRC files lack those markers.

     COCO has no pelvis, which every mapping needs as its root, nor a point between the
     shoulders: both are virtual, the hip and shoulder midpoints. The hip midpoint is exactly
     the default humanoid's pelvis site (its hip sites are fixed to the pelvis); the shoulder
     midpoint is its thorax site only in the rest pose. The ears' midpoint gives the imvip22
     chain, which has no face sites, a head centre. -->
<layout name="coco17">
  <keypoint name="nose"/>
  <keypoint name="eye_l" alias="left_eye LEye" optional="true"/>
  <keypoint name="eye_r" alias="right_eye REye" optional="true"/>
  <keypoint name="ear_l" alias="left_ear LEar" optional="true"/>
  <keypoint name="ear_r" alias="right_ear REar" optional="true"/>
  <keypoint name="shoulder_l" alias="left_shoulder LShoulder"/>
  <keypoint name="shoulder_r" alias="right_shoulder RShoulder"/>
  <keypoint name="elbow_l" alias="left_elbow LElbow"/>
  <keypoint name="elbow_r" alias="right_elbow RElbow"/>
  <keypoint name="wrist_l" alias="left_wrist LWrist"/>
  <keypoint name="wrist_r" alias="right_wrist RWrist"/>
  <keypoint name="hip_l" alias="left_hip LHip"/>
  <keypoint name="hip_r" alias="right_hip RHip"/>
  <keypoint name="knee_l" alias="left_knee LKnee"/>
  <keypoint name="knee_r" alias="right_knee RKnee"/>
  <keypoint name="ankle_l" alias="left_ankle LAnkle"/>
  <keypoint name="ankle_r" alias="right_ankle RAnkle"/>

  <virtual name="pelvis" mean="hip_l hip_r"/>            <!-- index 17 -->
  <virtual name="thorax" mean="shoulder_l shoulder_r"/>  <!-- index 18 -->
  <virtual name="head_center" mean="ear_l ear_r"/>       <!-- index 19 -->

  <!-- Links join only keypoints that are points of the model. The shoulder midpoint is not one:
       it rises when the clavicles shrug while the thorax site stays on the ribcage, so vectors
       from it read a shrug as a bent neck or trunk (on the model's own motions that costs
       degrees). It is mapped, for the first frame's alignment and for `inspect`, but linked
       nowhere; the shoulders stand in for it: shoulder -> nose carries the neck and
       pelvis -> shoulder the trunk. The ear line pins the head's turn and roll, ear -> nose its
       nod. The eyes are mapped but not linked: 6 cm apart, their direction is mostly noise.
       Without a spine keypoint the weak pull to the rest pose shares the trunk's bend between
       the pelvis, lumbar and thoracic joints. -->
  <mapping model="kinefit_humanoid" root="pelvis">
    <site keypoint="nose" site="nose"/>
    <site keypoint="eye_l" site="eye_l"/>
    <site keypoint="eye_r" site="eye_r"/>
    <site keypoint="ear_l" site="ear_l"/>
    <site keypoint="ear_r" site="ear_r"/>
    <site keypoint="shoulder_l" site="shoulder_l"/>
    <site keypoint="shoulder_r" site="shoulder_r"/>
    <site keypoint="elbow_l" site="elbow_l"/>
    <site keypoint="elbow_r" site="elbow_r"/>
    <site keypoint="wrist_l" site="wrist_l"/>
    <site keypoint="wrist_r" site="wrist_r"/>
    <site keypoint="hip_l" site="hip_l"/>
    <site keypoint="hip_r" site="hip_r"/>
    <site keypoint="knee_l" site="knee_l"/>
    <site keypoint="knee_r" site="knee_r"/>
    <site keypoint="ankle_l" site="ankle_l"/>
    <site keypoint="ankle_r" site="ankle_r"/>
    <site keypoint="pelvis" site="pelvis"/>
    <site keypoint="thorax" site="thorax"/>

    <local from="pelvis" to="hip_r"/>
    <local from="hip_r" to="knee_r"/>
    <local from="knee_r" to="ankle_r"/>
    <local from="pelvis" to="hip_l"/>
    <local from="hip_l" to="knee_l"/>
    <local from="knee_l" to="ankle_l"/>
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

  <!-- The paper's chain (mjcf/kinepose_imvip22.xml) has no face sites: nose, eyes and ears stay
       unmapped and the ears' midpoint stands for its Head joint, which sits at ear height. The
       shoulder midpoint is mapped to its Neck joint (straight above the pelvis, as the midpoint
       is) for the first frame's alignment, but, as on the humanoid, linked nowhere: that joint is
       11 cm above the chain's shoulders and does not follow the clavicles. -->
  <mapping model="kinepose_imvip22" root="pelvis">
    <site keypoint="pelvis" site="Pelvis"/>
    <site keypoint="hip_r" site="HipR"/>
    <site keypoint="knee_r" site="KneeR"/>
    <site keypoint="ankle_r" site="AnkleR"/>
    <site keypoint="hip_l" site="HipL"/>
    <site keypoint="knee_l" site="KneeL"/>
    <site keypoint="ankle_l" site="AnkleL"/>
    <site keypoint="thorax" site="Neck"/>
    <site keypoint="head_center" site="Head"/>
    <site keypoint="shoulder_l" site="ShoulderL"/>
    <site keypoint="elbow_l" site="ElbowL"/>
    <site keypoint="wrist_l" site="WristL"/>
    <site keypoint="shoulder_r" site="ShoulderR"/>
    <site keypoint="elbow_r" site="ElbowR"/>
    <site keypoint="wrist_r" site="WristR"/>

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
