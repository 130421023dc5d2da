// kinefit::fit: subject scaling, the fit, smoothing, the floor, the contact stage and the checks,
// composed from the layers below (kinefit/fit.hpp).
#include "kinefit/fit.hpp"

#include <iomanip>
#include <memory>
#include <sstream>

#include "api/fit_stages.hpp"
#include "api/reports.hpp"
#include "physics/contact_fit.hpp"
#include "physics/fit_physics.hpp"
#include "model/workspace.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/sequence_fit.hpp"
#include "solve/smoothing.hpp"

namespace kinefit {
namespace {

// With --contacts and a jitter cap: refits at most when the contact stage leaves it rougher.
constexpr int kContactCapRefits = 4;

}  // namespace

FitResult fit(const Model& given, const KeypointSequence& keypoints, const FitOptions& options, std::ostream* progress) {
  internal::checkFitOptions(given.impl(), keypoints, options);
  std::ostream silent(nullptr);
  std::ostream& log = progress ? *progress : silent;
  const bool quiet = progress == nullptr;

  FitResult result(given);
  nlohmann::json scale_report;
  std::shared_ptr<const internal::Model> model = given.shared();
  if (auto scaled = internal::scaledModel(*model, keypoints, options.scale, &result.scaled_mjcf, &scale_report)) {
    model = scaled;
  }
  result.model = Model(model);

  internal::SequenceFitOptions sequence = internal::sequenceOptions(*model, options, quiet);
  std::unique_ptr<internal::FitPhysics> physics;
  if (options.checks || options.contacts || options.ground.mode == GroundSpec::Mode::Auto) {
    physics = std::make_unique<internal::FitPhysics>(model);
  }
  internal::SequenceFit fit;
  nlohmann::json contacts_json = nullptr;
  std::vector<int> contact_iterations;
  // With --contacts the jitter cap must hold for what is written: when the contact stage makes
  // the result rougher than the cap, the fit runs again aiming lower by the overshoot (at most
  // kContactCapRefits times: the contact stage adds about the same roughness each time, but not
  // exactly: on the swing two refits were not always enough).
  internal::JitterCapOutput cap_output;
  for (;;) {
    fit = internal::fitSequence(*model, keypoints, sequence, log);
    // Everything after the fit (floor, contacts, remeasured errors, checks) sees the keypoints
    // the fit saw: without the single-frame spikes it dropped.
    const KeypointSequence& seen = internal::fittedKeypoints(fit, keypoints);
    if (options.smooth_window > 0) {
      fit.qpos = internal::savitzkyGolay(*model, fit.qpos, options.smooth_window, options.smooth_order);
    }
    // After smoothing: a constant shift commutes with it, and the keyframe and exports see it.
    result.ground = internal::placeOnGround(*model, physics.get(), seen, options.ground, &fit);
    // On the floor first: the contact terms hold the body on the floor the checks use.
    if (options.contacts) {
      const internal::ContactModel contact_model(model, physics->checks,
                                                 internal::contactOptions(options));
      internal::ContactWorkspace contact_ws(contact_model);
      const internal::ContactFitReport contact_report =
          internal::refineContacts(contact_model, contact_ws, seen, &fit.qpos, quiet, log);
      contacts_json = internal::contactReportJson(contact_model, contact_report);
      contact_iterations = contact_report.frame_iterations;
    }
    // The first fit settles the cap (an automatic one from the keypoints, which do not change).
    if (cap_output.refits == 0) cap_output.wanted = fit.jitter_cap.target;
    if (!(cap_output.wanted > 0 && options.contacts)) break;
    internal::Workspace ws(*model);
    cap_output.target = fit.jitter_cap.target;
    cap_output.ratio = internal::measureRoughness(*model, ws, seen, fit.qpos, fit.scale).ratio(internal::jitterFloor(sequence, seen));
    if (cap_output.ratio <= cap_output.wanted || cap_output.refits == kContactCapRefits) break;
    ++cap_output.refits;
    sequence.jitter_cap = cap_output.target * cap_output.wanted / cap_output.ratio;
  }
  const internal::JitterCap& cap = fit.jitter_cap;
  if (cap.target > 0 && cap.acceleration > 0) {
    std::ostringstream line;
    line << "jitter cap " << cap.target << std::fixed;
    if (options.jitter_cap == kAutomaticJitterCap) {
      line << " (automatic: bone lengths spread " << std::setprecision(1) << 100 * fit.length_spread
           << "% against noise " << std::setprecision(2) << 100 * fit.length_spread_noise << "%)";
    }
    line << std::setprecision(3) << ": jitter ratio " << cap.before << " -> " << cap.after
         << std::defaultfloat << " with acceleration weight " << cap.acceleration << "\n";
    log << line.str();
  }
  if (cap.target > 0 && cap.after > cap.target) {
    log << "kinefit: jitter cap " << cap.target << " not reached: jitter ratio " << cap.after
        << " at the strongest acceleration prior tried (" << cap.acceleration << ")\n";
  }
  if (options.contacts && cap_output.wanted > 0 && cap_output.ratio > cap_output.wanted) {
    log << "kinefit: jitter cap " << cap_output.wanted << " not reached after --contacts: jitter ratio "
        << cap_output.ratio << " after " << cap_output.refits << " refits\n";
  }
  const KeypointSequence& fitted = internal::fittedKeypoints(fit, keypoints);
  if (options.contacts || options.smooth_window > 0) internal::remeasureFrames(*model, fitted, &fit);

  std::unique_ptr<internal::FitChecks> checks;
  if (options.checks) {
    checks = std::make_unique<internal::FitChecks>(internal::checkFit(*physics, fit.qpos, keypoints.fps, &fitted));
    result.checks = checks->summaries;
    result.check_floor = internal::describeCheckFloor(*checks->model);
  }

  const nlohmann::json options_json = internal::optionsJson(keypoints, options, sequence, scale_report);
  nlohmann::json sections = {{"ground", internal::groundJson(result.ground)},
                             {"physics", checks ? internal::physicsJson(*checks) : nlohmann::json(nullptr)},
                             {"contacts", contacts_json},
                             {"jitter_cap", internal::jitterCapJson(options, fit, cap_output)}};
  sections["derived_keypoints"] = keypoints.derived;
  sections["initial_qpos"] = internal::initialQposJson(sequence);
  result.report = internal::fitReport(*model, keypoints, fit, options_json, sections);
  if (!result.scaled_mjcf.empty()) internal::nameScaledModel(given.impl().mjcf_path, &result.report);
  result.frame_table =
      internal::frameTable(fit, keypoints.fps, checks.get(), options.contacts ? &contact_iterations : nullptr);

  result.fps = keypoints.fps;
  result.qpos = std::move(fit.qpos);
  result.empty_frames = fit.empty_frames;
  result.spikes = fit.spikes;
  for (const internal::FrameReport& frame : fit.frames) {
    result.frames.push_back(
        {frame.fit.loss, frame.fit.mean_angle, frame.links, frame.fit.evaluations, frame.fit.status});
  }
  return result;
}

}  // namespace kinefit
