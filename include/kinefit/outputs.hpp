// Writing what fit and validate return: the files `kinefit fit` and `kinefit validate` write.
// Every file goes to a temporary name and is renamed, so a failure leaves no half-written file.
#pragma once

#include <string>

#include "kinefit/fit.hpp"
#include "kinefit/trajectory.hpp"
#include "kinefit/validate.hpp"

namespace kinefit {

// The optional files of a fit (README "Output files").
struct ExportOptions {
  bool mot = false;         // joint_angles.mot (OpenSim storage, degrees)
  bool poses = false;       // body_poses_global.csv, body_poses_local.csv
  bool velocities = false;  // body_velocities.csv, site_velocities.csv
  int keyframe = -1;        // keyframe_<K>.xml of fitted frame K; < 0: none
};

// Writes qpos.csv, qpos.npy, fit.json (result.report), model_scaled.xml (with scaling) and the
// exports into dir, creating it. Throws kinefit::Error for an unwritable folder or a keyframe
// outside the frames fitted.
void writeFitOutputs(const std::string& dir, const FitResult& result, const ExportOptions& exports = {});

// qpos.csv's text: header "frame,time,<qpos names>", one row per frame, time = frame / fps.
std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps);

// A trajectory as an F x nq float64 .npy (numpy.load reads it).
void writeQposNpy(const std::string& path, const QposTrajectory& qpos);

// Writes text to path through a temporary name and a rename; throws kinefit::Error naming path and
// the system's reason (a full disk, a missing folder).
void writeTextFile(const std::string& path, const std::string& text);

// validation.json (validation.report) at path, creating its folder.
void writeValidation(const std::string& path, const Validation& validation);

}  // namespace kinefit
