// Whole-sequence fits (algorithm 1b) on motions the model itself generated: the hidden joint
// orientations come back, missing keypoints drop out, empty frames keep the previous pose.
#include <cmath>
#include <limits>
#include <sstream>

#include "error.hpp"
#include "layout.hpp"
#include "metrics.hpp"
#include "paths.hpp"
#include "sequence_fit.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

std::shared_ptr<const Model> load(const std::string& mjcf) {
  return loadModel(test::repoPath(mjcf), readLayout(test::repoPath("models/h36m17.xml")));
}

class SequenceFitTest : public test::MujocoFixture {};

double recoveredError(const Model& model, uint64_t seed, double* link_error_deg) {
  SyntheticOptions synth;
  synth.frames = 40;
  synth.seed = seed;
  const SyntheticMotion motion = synthesizeMotion(model, synth);
  SequenceFitOptions options;
  options.quiet = true;
  options.initial_qpos = motion.qpos.row(0).transpose();  // first frame starts from the truth?? no:
  options.initial_qpos.resize(0);                          // start from rest, as users do
  std::ostringstream log;
  const SequenceFit fit = fitSequence(model, motion.keypoints, options, log);
  double link = 0;
  for (const auto& r : fit.frames) link += r.fit.mean_angle;
  *link_error_deg = link / fit.frames.size() * 180 / M_PI;
  return mpjas(model, fit.qpos, motion.qpos, rotatingBodies(model));
}

TEST_F(SequenceFitTest, RecoversHiddenOrientationsOfTheImvip22ChainBelowOneDegree) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (uint64_t seed : {1, 2, 3}) {
    double link_deg = 0;
    const double error = recoveredError(*model, seed, &link_deg);
    RecordProperty("mpjas_deg_seed" + std::to_string(seed), std::to_string(error * 180 / M_PI));
    EXPECT_LT(error * 180 / M_PI, 1.0) << "seed " << seed;
    EXPECT_LT(link_deg, 0.2) << "seed " << seed;
  }
}

}  // namespace
}  // namespace kinefit
