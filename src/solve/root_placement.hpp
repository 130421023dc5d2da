// Where the fitted body goes: the fit finds every frame's joint angles from link directions
// alone; the root translation then puts the root keypoint's site on the scaled root keypoint,
// and the whole trajectory moves by one shift that fits every keypoint's site on average, so
// that a model whose proportions differ from the subject's (longer legs, a higher pelvis site)
// splits the difference over the body instead of putting it all into the feet.
#pragma once

#include <Eigen/Core>

#include "kinefit/keypoints.hpp"
#include "kinefit/trajectory.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// Moves the root translation of qpos so that the root keypoint's site lands on target
// (runs kinematics in ws).
void placeRoot(const Model& model, Workspace& ws, const Eigen::Vector3d& target, Eigen::VectorXd* qpos);

// placeRoot on every frame of *qpos with the scaled root keypoint as target; a frame without the
// root keypoint keeps the previous frame's root translation.
void placeRoots(const Model& model, Workspace& ws, const KeypointSequence& keypoints, double scale,
                QposTrajectory* qpos);

// Per axis, the median over frames of the mean of scale * keypoint - site over the keypoints
// a frame has that map onto a site (the file's keypoints, not the layout's virtual ones, which
// only repeat them): the shift of the whole trajectory that best places the sites on the
// keypoints. A median of per-frame means: a shift that varied per frame would carry the
// keypoints' bone-length wobble into the root as jitter. Zero when no frame has a keypoint.
Eigen::Vector3d keypointShift(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                              const QposTrajectory& qpos, double scale);

}  // namespace kinefit::internal
