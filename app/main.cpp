// kinefit command line: parses arguments and calls the library's commands (src/commands.hpp).
#include <CLI/CLI.hpp>

#include <iostream>

#include "commands.hpp"
#include "error.hpp"
#include "mujoco_errors.hpp"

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*fit_app) return kinefit::runFit(fit, std::cout, std::cerr);
    if (*inspect_app) return kinefit::runInspect(inspect, std::cout);
    if (*synth_app) return kinefit::runSynth(synth, std::cout, std::cerr);
  } catch (const kinefit::Error& e) {
    std::cerr << "kinefit: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "kinefit: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
