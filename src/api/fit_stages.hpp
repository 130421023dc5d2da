// The stages of a fit that kinefit::fit (a sequence in memory) and kinefit::fitFile (a file,
// fitted a chunk at a time when it is long) share: checking options, scaling the model, the
// solver's options and fit.json's "options".
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "physics/contact_fit.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// Throws kinefit::Error for options that do not fit the keypoints (naming the option).
void checkFitOptions(const Model& model, const KeypointSequence& keypoints, const FitOptions& options);

// The scaled copy of the model for spec (null for ScaleSpec::Mode::None), loaded through a
// temporary file; its MJCF text goes to *mjcf_text and the scaling's report to *report. Auto
// measures the segments on keypoints.
std::shared_ptr<const Model> scaledModel(const Model& model, const KeypointSequence& keypoints, const ScaleSpec& spec,
                                         std::string* mjcf_text, nlohmann::json* report);

// The solver's options for a fit with options; quiet: no progress.
SequenceFitOptions sequenceOptions(const Model& model, const FitOptions& options, bool quiet);

// The jitter cap around the contact stage: the cap the result must hold (the options', or the
// automatic rule's choice; 0: none), the ratio after contacts, the cap of the last fit's
// search and how many times the fit ran again.
struct JitterCapOutput {
  double wanted = 0, ratio = 0, target = 0;
  int refits = 0;
};

// fit.json's "jitter_cap": null with --jitter-cap 0 (or automatic for an algorithm without
// windows), else the cap, what decided it and what it did.
nlohmann::json jitterCapJson(const FitOptions& options, const SequenceFit& fit, const JitterCapOutput& output);

// The contact stage's options for a fit with options (its terms and sweeps).
ContactFitOptions contactOptions(const FitOptions& options);

// fit.json's "options": the fit's own, the scaling's report and options.record on top.
nlohmann::json optionsJson(const KeypointSequence& keypoints, const FitOptions& options,
                           const SequenceFitOptions& sequence, const nlohmann::json& scale_report);

// fit.json's "initial_qpos": the pose of --init, or null.
nlohmann::json initialQposJson(const SequenceFitOptions& sequence);

}  // namespace kinefit::internal
