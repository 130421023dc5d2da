// What the fit assumes about noisy keypoints: links weighed by how well their length lets them
// show a direction, and a heavy-tailed temporal penalty that smooths noise without shrinking jumps.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "eval/bench_robustness.hpp"
#include "eval/metrics.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "model/workspace.hpp"
#include "options/algorithm_options.hpp"
#include "solve/link_residuals.hpp"
#include "solve/motion_statistics.hpp"
#include "solve/sequence_fit.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class NoisyPriorsTest : public test::MujocoFixture {};

std::vector<double> modelLinkLengths(const Model& model, const std::vector<SiteLink>& links) {
  Workspace ws(model);
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(model.mj->qpos0, model.mj->nq);
  updateSitePositions(model, ws);
  std::vector<double> lengths;
  for (const SiteLink& link : links) {
    const Eigen::Map<const Eigen::Vector3d> a(ws.data->site_xpos + 3 * link.site_from);
    const Eigen::Map<const Eigen::Vector3d> b(ws.data->site_xpos + 3 * link.site_to);
    lengths.push_back((b - a).norm());
  }
  return lengths;
}

TEST_F(NoisyPriorsTest, LinkWeightsAreAlikeForExactKeypointsAndFollowTheSquaredLengthUnderNoise) {
  const auto model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  // The layout's links; the bridges after them are weighed on the same scale, outside the mean.
  const std::vector<SiteLink> layout_links(model->local_links.begin(),
                                           model->local_links.begin() + model->layout_local_links);
  const std::vector<double> lengths = modelLinkLengths(*model, layout_links);
  double mean = 0;
  for (double l : lengths) mean += l / lengths.size();
  Workspace ws(*model);
  ResidualOptions exact;
  setLinkLengthWeights(*model, ws, 0.0, &exact);
  ASSERT_EQ(exact.local_link_weight.size(), model->local_links.size());
  ASSERT_EQ(exact.global_link_weight.size(), model->global_links.size());
  for (double w : exact.local_link_weight) EXPECT_NEAR(w, 1.0, 1e-12);
  // Noise of 0.1 rad on a link of mean length, 0.05 rad of mismatch: 1 / (0.05^2 + (0.1 mean /
  // L)^2), normalised to a mean of 1 over the set.
  ResidualOptions noisy;
  setLinkLengthWeights(*model, ws, 0.1, &noisy);
  double sum = 0;
  std::vector<double> expected;
  for (double l : lengths) {
    const double link_noise = 0.1 * mean / std::max(l, 0.2 * mean);
    expected.push_back(1 / (0.05 * 0.05 + link_noise * link_noise));
    sum += expected.back();
  }
  double weight_sum = 0;
  for (size_t i = 0; i < lengths.size(); ++i) {
    EXPECT_NEAR(noisy.local_link_weight[i], expected[i] * lengths.size() / sum, 1e-12) << i;
    weight_sum += noisy.local_link_weight[i];
  }
  EXPECT_NEAR(weight_sum, static_cast<double>(lengths.size()), 1e-9);
  const auto shortest = std::min_element(lengths.begin(), lengths.end()) - lengths.begin();
  const auto longest = std::max_element(lengths.begin(), lengths.end()) - lengths.begin();
  EXPECT_LT(noisy.local_link_weight[shortest], 0.5 * noisy.local_link_weight[longest]);
}

TEST_F(NoisyPriorsTest, CauchyPenaltyAndLengthWeightsRecoverNoisyProtocolMotionBetter) {
  // 2 cm of Gaussian noise on six protocol sequences, three of them with knees and elbows
  // snapping straight: each of the two changes lowers the error against the hidden truth. The
  // earlier default is a Huber penalty at the typical step (at least 0.02 rad), links alike.
  const auto model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  ProtocolOptions protocol_options;
  protocol_options.seed = 7;
  protocol_options.sequences_per_speed = 1;
  std::vector<ProtocolSequence> sequences;
  for (ProtocolSequence& s : kineposeProtocol(*model, protocol_options)) {
    if (s.boundary_case == 0) sequences.push_back(std::move(s));
  }
  ASSERT_EQ(sequences.size(), 6u);
  RobustnessCondition noise;
  noise.noise_sigma = 0.02;
  const std::vector<int> bodies = rotatingBodies(*model);
  auto pooled = [&](bool cauchy, bool by_length) {
    double sum = 0;
    for (size_t i = 0; i < sequences.size(); ++i) {
      const KeypointSequence keypoints = corruptKeypoints(*model, sequences[i].motion.keypoints, noise, 11 + i);
      SequenceFitOptions options = algorithmOptions("sequence");
      options.quiet = true;
      options.weigh_links_by_length = by_length;
      if (!cauchy) options.fast.temporal_huber = std::max(measureMotion(*model, keypoints).step, 0.02);
      std::ostringstream log;
      const SequenceFit fit = fitSequence(*model, keypoints, options, log);
      sum += mpjas(*model, fit.qpos, sequences[i].motion.qpos, bodies);
    }
    return sum / sequences.size();
  };
  const double before = pooled(false, false), cauchy = pooled(true, false), both = pooled(true, true);
  std::cout << "MPJAS under 2 cm noise: Huber, links alike " << before << "; Cauchy " << cauchy
            << "; Cauchy and length weights " << both << " rad\n";
  EXPECT_LT(cauchy, 0.97 * before);
  EXPECT_LT(both, 0.95 * cauchy);
}

}  // namespace
}  // namespace kinefit::internal
