// Writing a fitted trajectory: qpos.csv, qpos.npy and fit.json in an output folder. Each file is
// written to a temporary name and renamed, so a failure leaves no half-written file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit {

// qpos.csv text: header "frame,time,<qpos names>", one row per frame, time = frame / fps.
std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps);

// fit.json content: per-frame loss, mean link angle [deg], evaluations, status; totals; the
// options given (copied verbatim) and the kinefit version; then every member of sections (an
// object, e.g. ground and physics) as a top-level field.
nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const SequenceFit& fit,
                         const nlohmann::json& options, const nlohmann::json& sections = nlohmann::json::object());

// Creates dir if needed and writes the three files into it.
void writeFitOutputs(const std::string& dir, const Model& model, const KeypointSequence& keypoints,
                     const SequenceFit& fit, const nlohmann::json& options,
                     const nlohmann::json& sections = nlohmann::json::object());

}  // namespace kinefit
