// Layer api/: the public functions of include/kinefit/, composed from the layers below, and the
// JSON reports they write. May include util/, model/, io/, solve/, physics/ and include/kinefit/.
//
// The JSON documents kinefit writes: fit.json (fitReport, with its ground, physics and contacts
// sections) and validation.json (the same check fields). A fit's physics section and a
// validation.json have the same fields, so that one script reads both.
#pragma once

#include <nlohmann/json.hpp>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "physics/contact_fit.hpp"
#include "physics/fit_physics.hpp"
#include "physics/physics_checks.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// fit.json content: per-frame loss, mean link angle [deg], evaluations, status; totals; the
// options (copied verbatim) and the kinefit version; then every member of sections (an object,
// e.g. ground and physics) as a top-level field.
nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const SequenceFit& fit,
                         const nlohmann::json& options, const nlohmann::json& sections = nlohmann::json::object());

// fit.json's "ground" section.
nlohmann::json groundJson(const GroundPlacement& placement);

// validation.json's fields: one summary object per check, and per-frame arrays (SI units, null
// where not measured).
nlohmann::json checkSummaryJson(const CheckSummary& summary);
nlohmann::json checkFramesJson(const PhysicsModel& model, const CheckSeries& series);
nlohmann::json checkThresholdsJson(const CheckThresholds& thresholds);

// fit.json's "physics" section: floor, thresholds, pass, checks, foot_geoms, per_frame, seconds.
nlohmann::json physicsJson(const FitChecks& checks);

// fit.json's "contacts" section: the options of the contact stage and what it did.
nlohmann::json contactReportJson(const ContactModel& model, const ContactFitReport& report);

}  // namespace kinefit::internal
