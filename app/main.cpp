// kinefit command line: parses arguments and calls the library's commands (src/commands.hpp).
#include <CLI/CLI.hpp>

#include <iostream>

#include "commands.hpp"
#include "error.hpp"
#include "mujoco_errors.hpp"
#include "validate.hpp"

int main(int argc, char** argv) {
  kinefit::installMujocoErrorHandlers();
  CLI::App app{"kinefit: fit 3D keypoint sequences to MJCF humanoids (KinePose-style temporal IK on MuJoCo)"};
  app.set_version_flag("--version", KINEFIT_VERSION);
  app.require_subcommand(1);

  kinefit::FitCommand fit;
  CLI::App* fit_app = app.add_subcommand("fit", "Fit a keypoint sequence and write qpos.csv, qpos.npy, fit.json");
  fit_app->add_option("keypoints", fit.keypoints, "Keypoint file: .txt (F*J rows of x y z), .npy (F x J x 3), .csv")
      ->required();
  fit_app->add_option("--out", fit.out, "Output folder")->required();
  fit_app->add_option("--model", fit.model, "MJCF model")->capture_default_str();
  fit_app->add_option("--layout", fit.layout, "Keypoint layout name (models/NAME.xml) or XML path")->capture_default_str();
  fit_app->add_option("--format", fit.format, "Input format: auto, txt, npy, csv")->capture_default_str();
  fit_app->add_option("--up", fit.up, "The input's up axis: x, y, z, -x, -y, -z (MotionBERT camera output: -y)")
      ->capture_default_str();
  fit_app->add_option("--units", fit.units, "Input units: m, cm, mm, auto")->capture_default_str();
  fit_app->add_option("--fps", fit.fps, "Frames per second of the input")->capture_default_str();
  fit_app->add_option("--algorithm", fit.algorithm,
                      "1a (each frame from the initial pose), 1b (from the previous frame), 2_M (patches of M frames)")
      ->capture_default_str();
  fit_app->add_option("--lambda", fit.lambda,
                      "Temporal weight of 2_M (paper: 0.7 slow, 0.5 medium, 0.3 fast motion)")
      ->capture_default_str();
  fit_app->add_option("--neutral-weight", fit.neutral_weight, "Pull of unseen joints towards the rest pose")
      ->capture_default_str();
  fit_app->add_option("--max-evaluations", fit.max_evaluations, "Objective evaluations per frame at most")
      ->capture_default_str();
  fit_app->add_flag("--quiet", fit.quiet, "No progress on stderr");

  kinefit::InspectCommand inspect;
  CLI::App* inspect_app = app.add_subcommand("inspect", "Show a model's bodies, joints, sites and a layout check");
  inspect_app->add_option("model", inspect.model, "MJCF model")->capture_default_str();
  inspect_app->add_option("--layout", inspect.layout, "Keypoint layout to check against the model");

  kinefit::SynthCommand synth;
  CLI::App* synth_app = app.add_subcommand("synth", "Generate a synthetic keypoint sequence with hidden ground truth");
  synth_app->add_option("--out", synth.out, "Output folder")->required();
  synth_app->add_option("--model", synth.model, "MJCF model")->capture_default_str();
  synth_app->add_option("--layout", synth.layout, "Keypoint layout")->capture_default_str();
  synth_app->add_option("--format", synth.format, "Keypoint file format: csv, npy, txt")->capture_default_str();
  synth_app->add_option("--frames", synth.frames, "Number of frames")->capture_default_str();
  synth_app->add_option("--fps", synth.fps, "Frames per second")->capture_default_str();
  synth_app->add_option("--seed", synth.seed, "Random seed")->capture_default_str();
  synth_app->add_option("--max-step", synth.max_step_deg, "Largest joint change per frame [deg]")->capture_default_str();
  synth_app->add_flag("--quiet", synth.quiet, "No progress on stderr");

  kinefit::ValidateCommand validate;
  CLI::App* validate_app = app.add_subcommand(
      "validate", "Headless physical checks of a qpos trajectory (exit 0 all pass, 1 a check fails, 2 bad input)");
  validate_app->add_option("--model", validate.model, "MJCF model or scene")->capture_default_str();
  validate_app->add_option("--qpos", validate.qpos, "qpos.csv or qpos.npy (frames x nq)")->required();
  validate_app->add_option("--keypoints", validate.keypoints, "Keypoints to add the link-direction check");
  validate_app->add_option("--layout", validate.layout, "Keypoint layout")->capture_default_str();
  validate_app->add_option("--format", validate.format, "Keypoint format")->capture_default_str();
  validate_app->add_option("--up", validate.up, "The keypoints' up axis")->capture_default_str();
  validate_app->add_option("--out", validate.out, "Folder (or .json file) for validation.json");
  validate_app->add_option("--ground", validate.ground, "auto (the model's floor, else z = 0), none, or a height [m]")
      ->capture_default_str();
  validate_app->add_option("--fps", validate.fps, "Frames per second")->capture_default_str();
  validate_app->add_option("--foot-contact-tolerance", validate.foot_contact_tolerance, "[m]")->capture_default_str();
  auto& t = validate.thresholds;
  validate_app->add_option("--max-floor-penetration", t.max_floor_penetration, "[m]")->capture_default_str();
  validate_app->add_option("--max-self-penetration", t.max_self_penetration, "[m]")->capture_default_str();
  validate_app->add_option("--max-float", t.max_mean_float, "Mean height of the lowest geom [m]")->capture_default_str();
  validate_app->add_option("--skating-speed", t.skating_speed, "A planted foot faster than this skates [m/s]")
      ->capture_default_str();
  validate_app->add_option("--max-skating-ratio", t.max_skating_ratio, "Share of frame pairs with skating")
      ->capture_default_str();
  validate_app->add_option("--max-jitter", t.max_mean_jitter, "Mean site acceleration [m/s^2]")->capture_default_str();
  validate_app->add_option("--joint-range-tolerance", t.joint_range_tolerance, "[rad]")->capture_default_str();
  validate_app->add_option("--max-link-angle", t.max_mean_link_angle, "Mean link-direction error [rad]")
      ->capture_default_str();
  validate_app->add_flag("--quiet", validate.quiet, "Only the verdict line");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*fit_app) return kinefit::runFit(fit, std::cout, std::cerr);
    if (*inspect_app) return kinefit::runInspect(inspect, std::cout);
    if (*synth_app) return kinefit::runSynth(synth, std::cout, std::cerr);
    if (*validate_app) return kinefit::runValidate(validate, std::cout, std::cerr);
  } catch (const kinefit::Error& e) {
    std::cerr << "kinefit: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "kinefit: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
