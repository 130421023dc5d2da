// kinefit: 3D keypoint sequences in, joint-angle trajectories of an MJCF humanoid out.
//
//   const kinefit::Model model = kinefit::Model::load("mjcf/humanoid.xml", "h36m17");
//   kinefit::KeypointOptions input;
//   input.up = kinefit::parseUpAxis("-y");
//   const kinefit::KeypointInput keypoints = kinefit::readKeypoints(model, "swing.npy", input);
//   const kinefit::FitResult result = kinefit::fit(model, keypoints.keypoints);
//   kinefit::writeFitOutputs("out/swing", result);  // qpos.csv, qpos.npy, fit.json
//
// The flow is keypoints -> layout -> fit -> ground -> contacts -> checks -> outputs:
//  - model.hpp       the MJCF model and its keypoint layout (Model), initial poses
//  - keypoints.hpp   reading and preparing keypoints (files or arrays, any up axis and unit)
//  - fit.hpp         fit(): options in, qpos and reports out
//  - validate.hpp    validate(): physical checks of any qpos trajectory; reading qpos files
//  - outputs.hpp     the files fit and validate write
//  - option_text.hpp option values as typed on a command line ("auto", "-y", "10:50")
//  - evaluation.hpp  synthetic motion, scoring against a truth, the benchmarks
// Every function throws kinefit::Error (error.hpp) with a one-line message for bad input.
#pragma once

#include "kinefit/error.hpp"
#include "kinefit/evaluation.hpp"
#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/option_text.hpp"
#include "kinefit/outputs.hpp"
#include "kinefit/trajectory.hpp"
#include "kinefit/validate.hpp"

// The library's version, e.g. "0.1.0".
namespace kinefit {
const char* version();
}
