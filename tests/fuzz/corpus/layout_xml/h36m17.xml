<?xml version="1.0" encoding="UTF-8"?>
<!-- Human3.6M 17-keypoint layout, as emitted by VideoPose3D, MotionBERT and most 3D lifters.
     Keypoint order is the input order. Each <mapping> says where the keypoints sit on one MJCF
     model and which keypoint pairs make the link vectors of the fit's loss (SPEC.md):
     <local> vectors join neighbouring keypoints along the chain; <global> vectors run from the
     root to upper-body keypoints and pin joints that have no keypoint of their own (clavicles,
     lower spine). site_from/site_to override the keypoint's own site for that one vector.
     Aliases (other names a CSV header or TRC marker may use) are OpenPose's and Pose2Sim's, and
     VideoPose3D's RFoot/LFoot for the ankles. The thorax has none: OpenPose's "Neck" lies
     between the shoulders, but Human3.6M's own "Neck/Nose" is keypoint 9. -->
<layout name="h36m17">
  <keypoint name="pelvis" alias="Hip MidHip"/>
  <keypoint name="hip_r" alias="RHip"/>
  <keypoint name="knee_r" alias="RKnee"/>
  <keypoint name="ankle_r" alias="RAnkle RFoot"/>
  <keypoint name="hip_l" alias="LHip"/>
  <keypoint name="knee_l" alias="LKnee"/>
  <keypoint name="ankle_l" alias="LAnkle LFoot"/>
  <keypoint name="spine"/>
  <keypoint name="thorax"/>
  <keypoint name="nose"/>       <!-- "neck/nose" in Human3.6M -->
  <keypoint name="head"/>       <!-- top of the head -->
  <keypoint name="shoulder_l" alias="LShoulder"/>
  <keypoint name="elbow_l" alias="LElbow"/>
  <keypoint name="wrist_l" alias="LWrist"/>
  <keypoint name="shoulder_r" alias="RShoulder"/>
  <keypoint name="elbow_r" alias="RElbow"/>
  <keypoint name="wrist_r" alias="RWrist"/>

  <mapping model="kinefit_humanoid" root="pelvis">
    <site keypoint="pelvis" site="pelvis"/>
    <site keypoint="hip_r" site="hip_r"/>
    <site keypoint="knee_r" site="knee_r"/>
    <site keypoint="ankle_r" site="ankle_r"/>
    <site keypoint="hip_l" site="hip_l"/>
    <site keypoint="knee_l" site="knee_l"/>
    <site keypoint="ankle_l" site="ankle_l"/>
    <site keypoint="spine" site="spine"/>
    <site keypoint="thorax" site="thorax"/>
    <site keypoint="nose" site="nose"/>
    <site keypoint="head" site="head_top"/>
    <site keypoint="shoulder_l" site="shoulder_l"/>
    <site keypoint="elbow_l" site="elbow_l"/>
    <site keypoint="wrist_l" site="wrist_l"/>
    <site keypoint="shoulder_r" site="shoulder_r"/>
    <site keypoint="elbow_r" site="elbow_r"/>
    <site keypoint="wrist_r" site="wrist_r"/>

    <local from="pelvis" to="hip_r"/>
    <local from="hip_r" to="knee_r"/>
    <local from="knee_r" to="ankle_r"/>
    <local from="pelvis" to="hip_l"/>
    <local from="hip_l" to="knee_l"/>
    <local from="knee_l" to="ankle_l"/>
    <local from="pelvis" to="spine"/>
    <local from="spine" to="thorax"/>
    <local from="thorax" to="nose"/>
    <local from="nose" to="head"/>
    <local from="thorax" to="shoulder_l"/>
    <local from="shoulder_l" to="elbow_l"/>
    <local from="elbow_l" to="wrist_l"/>
    <local from="thorax" to="shoulder_r"/>
    <local from="shoulder_r" to="elbow_r"/>
    <local from="elbow_r" to="wrist_r"/>

    <global from="pelvis" to="thorax"/>
    <global from="pelvis" to="head"/>
    <global from="pelvis" to="shoulder_l"/>
    <global from="pelvis" to="shoulder_r"/>
    <global from="pelvis" to="elbow_l"/>
    <global from="pelvis" to="elbow_r"/>
    <global from="pelvis" to="wrist_l"/>
    <global from="pelvis" to="wrist_r"/>
  </mapping>

  <!-- The paper's chain (mjcf/kinepose_imvip22.xml): sites are named after its joints. It has
       no nose, so that keypoint is left unmapped; the thorax keypoint sits at its Neck joint and
       the spine keypoint at SpineUp. The pelvis-to-SpineLow vector takes the spine keypoint's
       direction, which is what fixes pelvic tilt in the paper's pairing as well. -->
  <mapping model="kinepose_imvip22" root="pelvis">
    <site keypoint="pelvis" site="Pelvis"/>
    <site keypoint="hip_r" site="HipR"/>
    <site keypoint="knee_r" site="KneeR"/>
    <site keypoint="ankle_r" site="AnkleR"/>
    <site keypoint="hip_l" site="HipL"/>
    <site keypoint="knee_l" site="KneeL"/>
    <site keypoint="ankle_l" site="AnkleL"/>
    <site keypoint="spine" site="SpineUp"/>
    <site keypoint="thorax" site="Neck"/>
    <site keypoint="head" site="Head"/>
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
    <local from="pelvis" to="spine" site_to="SpineLow"/>
    <local from="spine" to="thorax"/>
    <local from="thorax" to="head"/>
    <local from="spine" to="shoulder_l"/>
    <local from="shoulder_l" to="elbow_l"/>
    <local from="elbow_l" to="wrist_l"/>
    <local from="spine" to="shoulder_r"/>
    <local from="shoulder_r" to="elbow_r"/>
    <local from="elbow_r" to="wrist_r"/>
    <local from="shoulder_l" to="shoulder_r"/>

    <global from="pelvis" to="spine"/>
    <global from="pelvis" to="thorax"/>
    <global from="pelvis" to="head"/>
    <global from="pelvis" to="shoulder_l"/>
    <global from="pelvis" to="shoulder_r"/>
    <global from="pelvis" to="elbow_l"/>
    <global from="pelvis" to="elbow_r"/>
    <global from="pelvis" to="wrist_l"/>
    <global from="pelvis" to="wrist_r"/>
  </mapping>
</layout>
