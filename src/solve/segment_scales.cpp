#include "solve/segment_scales.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>

#include "kinefit/error.hpp"
#include "model/mjcf_scaling.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {
namespace {

using RowMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

double median(std::vector<double> values) {
  const size_t n = values.size();
  std::sort(values.begin(), values.end());
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// ---------------------------------------------------------------------------------------------
// Estimation

// One piece of a link's path, expressed in one body's frame: the site offset of an end, or a
// child body's offset from its parent. Scaling that body scales the piece.
struct Piece {
  int body = 0;
  Eigen::Vector3d rest;  // world-frame vector at qpos0
  bool claims = true;    // false for the far end's site offset, which belongs to that body's own segment
};

struct LinkPath {
  int link = 0;  // index into model.local_links
  std::vector<Piece> pieces;
  double rest_length = 0;
  bool rigid = true;  // all pieces in one rigid body (or welded bodies): the length never changes
  // Its ends lie on two bodies welded together (the ankle on the foot, the heel on the sole welded
  // under it): the link measures a detail of the segment's shape, such as the ankle's height
  // above the sole, which shoes and keypoint conventions change far more than body size does.
  bool welded_detail = false;
};

// The body whose frame moves with body b: b itself, or the nearest ancestor with a joint.
int rigidGroup(const mjModel* m, int b) {
  while (b > 0 && m->body_jntnum[b] == 0 && m->body_parentid[b] > 0) b = m->body_parentid[b];
  return b;
}

std::vector<int> ancestry(const mjModel* m, int body) {
  std::vector<int> chain;
  for (int b = body; b > 0; b = m->body_parentid[b]) chain.push_back(b);
  chain.push_back(0);
  return chain;
}

LinkPath linkPath(const mjModel* m, const mjData* d, const SiteLink& link, int index) {
  auto rotation = [&](int body) { return Eigen::Map<const RowMatrix3>(d->xmat + 9 * body); };
  auto vec = [](const double* v) { return Eigen::Map<const Eigen::Vector3d>(v); };
  const int from_body = m->site_bodyid[link.site_from], to_body = m->site_bodyid[link.site_to];
  const std::vector<int> up = ancestry(m, from_body), down = ancestry(m, to_body);
  int common = 0;
  for (int b : up) {
    if (std::find(down.begin(), down.end(), b) != down.end()) {
      common = b;
      break;
    }
  }
  LinkPath path;
  path.link = index;
  path.pieces.push_back({from_body, -(rotation(from_body) * vec(m->site_pos + 3 * link.site_from)), true});
  for (int b : up) {
    if (b == common) break;
    const int parent = m->body_parentid[b];
    path.pieces.push_back({parent, -(rotation(parent) * vec(m->body_pos + 3 * b)), true});
  }
  for (int b : down) {
    if (b == common) break;
    const int parent = m->body_parentid[b];
    path.pieces.push_back({parent, rotation(parent) * vec(m->body_pos + 3 * b), true});
  }
  path.pieces.push_back({to_body, rotation(to_body) * vec(m->site_pos + 3 * link.site_to), to_body == from_body});
  path.pieces.erase(std::remove_if(path.pieces.begin(), path.pieces.end(),
                                   [](const Piece& p) { return p.rest.norm() < 1e-9 || p.body == 0; }),
                    path.pieces.end());
  path.rest_length = (vec(d->site_xpos + 3 * link.site_to) - vec(d->site_xpos + 3 * link.site_from)).norm();
  for (const Piece& p : path.pieces) {
    if (rigidGroup(m, p.body) != rigidGroup(m, path.pieces.front().body)) path.rigid = false;
  }
  path.welded_detail = from_body != to_body && rigidGroup(m, from_body) == rigidGroup(m, to_body);
  return path;
}

// The name of the mirror-image keypoint ("hip_l" -> "hip_r", "LeftHip" -> "RightHip",
// "HipL" -> "HipR"), or "" when the name has no side.
std::string mirrorName(const std::string& name) {
  auto endsWith = [&](const std::string& s) {
    return name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  auto startsWith = [&](const std::string& s) { return name.size() > s.size() && name.compare(0, s.size(), s) == 0; };
  const std::pair<std::string, std::string> suffixes[] = {{"_l", "_r"}, {"_left", "_right"}, {"Left", "Right"},
                                                          {"_L", "_R"}};
  for (const auto& [a, b] : suffixes) {
    if (endsWith(a)) return name.substr(0, name.size() - a.size()) + b;
    if (endsWith(b)) return name.substr(0, name.size() - b.size()) + a;
  }
  const std::pair<std::string, std::string> prefixes[] = {{"l_", "r_"}, {"left_", "right_"}, {"Left", "Right"},
                                                          {"L_", "R_"}};
  for (const auto& [a, b] : prefixes) {
    if (startsWith(a)) return b + name.substr(a.size());
    if (startsWith(b)) return a + name.substr(b.size());
  }
  // CamelCase side letter at the end: HipL / HipR.
  if (name.size() > 1 && std::islower(static_cast<unsigned char>(name[name.size() - 2]))) {
    if (name.back() == 'L') return name.substr(0, name.size() - 1) + "R";
    if (name.back() == 'R') return name.substr(0, name.size() - 1) + "L";
  }
  return "";
}

struct RobustRatio {
  double ratio = 0, keypoint_length = 0;
  int used = 0, rejected = 0;
};

RobustRatio robustRatio(const std::vector<double>& ratios, const std::vector<double>& lengths, double mads) {
  RobustRatio r;
  if (ratios.empty()) return r;
  const double centre = median(ratios);
  std::vector<double> deviation(ratios.size());
  for (size_t i = 0; i < ratios.size(); ++i) deviation[i] = std::abs(ratios[i] - centre);
  // A floor on the threshold keeps exact data (MAD at rounding level) from rejecting frames.
  const double threshold = std::max(mads * 1.4826 * median(deviation), 1e-9 * std::abs(centre));
  std::vector<double> kept, kept_lengths;
  for (size_t i = 0; i < ratios.size(); ++i) {
    if (deviation[i] <= threshold) {
      kept.push_back(ratios[i]);
      kept_lengths.push_back(lengths[i]);
    }
  }
  r.ratio = median(kept);
  r.keypoint_length = median(kept_lengths);
  r.used = static_cast<int>(kept.size());
  r.rejected = static_cast<int>(ratios.size() - kept.size());
  return r;
}

// Per body: the factor of the links whose paths it holds (weighted by the piece lengths), or
// for a body on no link its parent's factor (the root's: fallback).
std::vector<double> bodyFactors(const mjModel* m, const std::vector<LinkPath>& paths,
                                const std::vector<double>& link_factor, double fallback,
                                const std::vector<double>* keep) {
  std::vector<double> sum(m->nbody, 0.0), weight(m->nbody, 0.0);
  for (size_t l = 0; l < paths.size(); ++l) {
    for (const Piece& p : paths[l].pieces) {
      if (!p.claims) continue;
      sum[p.body] += p.rest.norm() * link_factor[l];
      weight[p.body] += p.rest.norm();
    }
  }
  std::vector<double> factor(m->nbody, 1.0);
  for (int b = 1; b < m->nbody; ++b) {
    const int parent = m->body_parentid[b];
    if (keep && std::isfinite((*keep)[b])) {
      factor[b] = (*keep)[b];
    } else if (weight[b] > 0) {
      factor[b] = sum[b] / weight[b];
    } else {
      factor[b] = parent == 0 ? fallback : factor[parent];
    }
  }
  return factor;
}

// Gauss-Newton on the bodies that hold link pieces: residual_l = |sum_p s_b(p) v_p| / L_l - f_l,
// plus a weak pull to the initial factors, which decides what the links cannot (a link through
// the thorax and a clavicle fixes only their combination).
std::vector<double> refineFactors(const mjModel* m, const std::vector<LinkPath>& paths,
                                  const std::vector<double>& link_factor, const std::vector<double>& initial) {
  std::vector<int> variable(m->nbody, -1);
  int n = 0;
  for (const LinkPath& path : paths) {
    for (const Piece& p : path.pieces) {
      if (variable[p.body] < 0) variable[p.body] = n++;
    }
  }
  Eigen::VectorXd s(n), s0(n);
  for (int b = 0; b < m->nbody; ++b) {
    if (variable[b] >= 0) s[variable[b]] = s0[variable[b]] = initial[b];
  }
  const double regularisation = 1e-3;
  for (int iteration = 0; iteration < 30; ++iteration) {
    Eigen::MatrixXd normal = regularisation * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd gradient = regularisation * (s - s0);
    for (size_t l = 0; l < paths.size(); ++l) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Piece& p : paths[l].pieces) sum += s[variable[p.body]] * p.rest;
      const double length = sum.norm();
      if (length < 1e-12) continue;
      const double residual = length / paths[l].rest_length - link_factor[l];
      Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
      for (const Piece& p : paths[l].pieces) row[variable[p.body]] += sum.dot(p.rest) / (length * paths[l].rest_length);
      normal += row * row.transpose();
      gradient += residual * row;
    }
    const Eigen::VectorXd step = normal.ldlt().solve(-gradient);
    s += step;
    if (step.norm() < 1e-13) break;
  }
  std::vector<double> refined(m->nbody, std::numeric_limits<double>::quiet_NaN());
  for (int b = 0; b < m->nbody; ++b) {
    if (variable[b] >= 0) refined[b] = s[variable[b]];
  }
  return refined;
}

// With anchor_pose_dependent (and no poses), links whose length changes with the pose take the
// median factor of the rigid links instead of their rest-length ratio.
ScaleEstimate estimateWith(const Model& model, const KeypointSequence& keypoints, const QposTrajectory* poses,
                           const ScaleEstimateOptions& options, bool anchor_pose_dependent = false) {
  const mjModel* m = model.mj.get();
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mj_kinematics(m, d.get());

  std::vector<LinkPath> paths;
  for (size_t i = 0; i < model.local_links.size(); ++i) {
    const SiteLink& link = model.local_links[i];
    if (link.bridge()) continue;  // its length follows the bend it bridges
    // A link that points a model site at another keypoint's site (a layout override) has no
    // length in common with its keypoints.
    if (link.site_from != model.keypoint_site[link.keypoint_from] ||
        link.site_to != model.keypoint_site[link.keypoint_to]) {
      continue;
    }
    LinkPath path = linkPath(m, d.get(), link, static_cast<int>(i));
    if (path.rest_length > 1e-6 && !path.pieces.empty()) paths.push_back(path);
  }

  // Keypoint lengths and ratios, per link and frame.
  std::vector<std::vector<double>> ratios(paths.size()), lengths(paths.size());
  for (int f = 0; f < keypoints.frames; ++f) {
    if (poses) {
      mju_copy(d->qpos, poses->row(f).data(), m->nq);
      mj_kinematics(m, d.get());
    }
    for (size_t l = 0; l < paths.size(); ++l) {
      const SiteLink& link = model.local_links[paths[l].link];
      if (!keypoints.present(f, link.keypoint_from) || !keypoints.present(f, link.keypoint_to)) continue;
      const double length = (keypoints.point(f, link.keypoint_to) - keypoints.point(f, link.keypoint_from)).norm();
      double model_length = paths[l].rest_length;
      if (poses) {
        model_length = (Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_to) -
                        Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_from))
                           .norm();
      }
      if (model_length < 1e-9) continue;
      ratios[l].push_back(length / model_length);
      lengths[l].push_back(length);
    }
  }

  ScaleEstimate estimate;
  std::vector<LinkPath> measured;
  std::vector<double> link_factor;
  const std::vector<std::string>& names = model.layout.keypoints;
  for (size_t l = 0; l < paths.size(); ++l) {
    const RobustRatio r = robustRatio(ratios[l], lengths[l], options.outlier_mads);
    if (r.used == 0) continue;
    const SiteLink& link = model.local_links[paths[l].link];
    SegmentScale segment;
    segment.keypoint_from = names[link.keypoint_from];
    segment.keypoint_to = names[link.keypoint_to];
    segment.site_from = model.siteName(link.site_from);
    segment.site_to = model.siteName(link.site_to);
    for (const Piece& p : paths[l].pieces) {
      const std::string body = model.bodyName(p.body);
      if (p.claims && std::find(segment.bodies.begin(), segment.bodies.end(), body) == segment.bodies.end()) {
        segment.bodies.push_back(body);
      }
    }
    segment.model_length = paths[l].rest_length;
    segment.keypoint_length = r.keypoint_length;
    segment.frames_used = r.used;
    segment.frames_rejected = r.rejected;
    segment.ratio = segment.factor = r.ratio;
    segment.pose_dependent = !paths[l].rigid;
    estimate.segments.push_back(segment);
    measured.push_back(paths[l]);
  }
  if (estimate.segments.empty()) {
    throw Error(keypoints.source + ": no frame has both keypoints of any link of layout '" + model.layout.name +
                "', so segment lengths cannot be estimated");
  }

  if (options.average_symmetric) {
    auto mirrored = [](const std::string& name) {
      const std::string other = mirrorName(name);
      return other.empty() ? name : other;  // "pelvis" is its own mirror image
    };
    for (SegmentScale& a : estimate.segments) {
      for (const SegmentScale& b : estimate.segments) {
        if (&a != &b && mirrored(a.keypoint_from) == b.keypoint_from && mirrored(a.keypoint_to) == b.keypoint_to) {
          a.factor = 0.5 * (a.ratio + b.ratio);
        }
      }
    }
  }
  if (anchor_pose_dependent) {
    std::vector<double> rigid;
    for (const SegmentScale& segment : estimate.segments) {
      if (!segment.pose_dependent) rigid.push_back(segment.factor);
    }
    for (SegmentScale& segment : estimate.segments) {
      if (segment.pose_dependent && !rigid.empty()) segment.factor = median(rigid);
    }
  }
  for (const SegmentScale& segment : estimate.segments) {
    if (!(segment.factor >= options.min_factor && segment.factor <= options.max_factor)) {
      throw Error(keypoints.source + ": the keypoints' " + segment.keypoint_from + "-" + segment.keypoint_to +
                  " length is " + formatScaleFactor(segment.factor) + " times the model's (allowed " +
                  formatScaleFactor(options.min_factor) + " to " + formatScaleFactor(options.max_factor) +
                  "); are the keypoints in metres (--units)?");
    }
    link_factor.push_back(segment.factor);
  }
  estimate.median_factor = median(link_factor);
  // A segment far from the others' size is a keypoint placed elsewhere than its site (MotionBERT's
  // "head" sits near the nose, not at the vertex): treat it as unmeasured.
  std::vector<LinkPath> plausible_paths;
  std::vector<double> plausible_factors;
  for (size_t l = 0; l < estimate.segments.size(); ++l) {
    SegmentScale& segment = estimate.segments[l];
    const double relative = segment.factor / estimate.median_factor;
    // A welded detail (the foot's height) may differ from body size by far more: a 119 mm ankle
    // keypoint over a 68 mm model ankle is 1.5 times a median factor of 0.9 (Pose2Sim's trial).
    segment.implausible = !measured[l].welded_detail &&
                          (relative > options.max_relative_factor || relative < 1 / options.max_relative_factor);
    if (!segment.implausible) {
      plausible_paths.push_back(measured[l]);
      plausible_factors.push_back(segment.factor);
    }
  }
  measured = plausible_paths;
  link_factor = plausible_factors;

  const std::vector<double> initial = bodyFactors(m, measured, link_factor, estimate.median_factor, nullptr);
  const std::vector<double> refined = refineFactors(m, measured, link_factor, initial);
  std::vector<double> factor = bodyFactors(m, measured, link_factor, estimate.median_factor, &refined);
  if (options.average_symmetric) {
    const std::vector<double> sided = factor;
    for (int b = 1; b < m->nbody; ++b) {
      const int mirror = mj_name2id(m, mjOBJ_BODY, mirrorName(model.bodyName(b)).c_str());
      if (mirror > 0 && mirror != b) factor[b] = 0.5 * (sided[b] + sided[mirror]);
    }
  }
  for (int b = 1; b < m->nbody; ++b) {
    const std::string name = model.bodyName(b);
    if (!(factor[b] >= options.min_factor && factor[b] <= options.max_factor)) {
      throw Error(keypoints.source + ": the scale of body '" + name + "' came out as " + formatScaleFactor(factor[b]) +
                  " (allowed " + formatScaleFactor(options.min_factor) + " to " + formatScaleFactor(options.max_factor) +
                  "); the keypoints' segment lengths disagree too much with each other");
    }
    if (!name.empty()) estimate.body_scale[name] = factor[b];
  }
  return estimate;
}

KeypointSequence evenSubset(const KeypointSequence& keypoints, int max_frames) {
  const int stride = std::max(1, (keypoints.frames + max_frames - 1) / std::max(max_frames, 1));
  KeypointSequence subset = keypoints;
  subset.frames = (keypoints.frames + stride - 1) / stride;
  const size_t row = static_cast<size_t>(keypoints.keypoints);
  subset.xyz.resize(subset.frames * row * 3);
  if (!keypoints.confidence.empty()) subset.confidence.resize(subset.frames * row);
  for (int i = 0; i < subset.frames; ++i) {
    const size_t f = static_cast<size_t>(i) * stride;
    std::copy_n(keypoints.xyz.begin() + f * row * 3, row * 3, subset.xyz.begin() + i * row * 3);
    if (!keypoints.confidence.empty()) {
      std::copy_n(keypoints.confidence.begin() + f * row, row, subset.confidence.begin() + i * row);
    }
  }
  return subset;
}

void setScaledLengths(const Model& model, ScaleEstimate& estimate) {
  const std::shared_ptr<const Model> scaled = loadScaledModel(model, estimate.body_scale);
  const std::vector<double> lengths = restLinkLengths(*scaled);
  for (SegmentScale& segment : estimate.segments) {
    for (size_t l = 0; l < model.local_links.size(); ++l) {
      const SiteLink& link = model.local_links[l];
      if (model.siteName(link.site_from) == segment.site_from && model.siteName(link.site_to) == segment.site_to) {
        segment.scaled_length = lengths[l];
        segment.factor = lengths[l] / segment.model_length;
      }
    }
  }
}

}  // namespace

ScaleEstimate estimateSegmentScales(const Model& model, const KeypointSequence& keypoints,
                                    const ScaleEstimateOptions& options) {
  if (options.model_lengths == ModelLengths::Rest || keypoints.frames == 0) {
    ScaleEstimate estimate = estimateWith(model, keypoints, nullptr, options);
    setScaledLengths(model, estimate);
    return estimate;
  }
  const KeypointSequence subset = evenSubset(keypoints, options.max_pose_frames);
  // Pass 0: links whose length does not depend on the pose (limbs, head) give their rest-length
  // ratios; the others (trunk links whose sites sit off the joints between them) start at the
  // median of those, the subject's overall size. Each further pass fits the model scaled so far,
  // whose root-to-limb directions then agree with the keypoints, and multiplies in the factors
  // measured at the fitted poses. Starting from a fit of the unscaled model instead, or from the
  // trunk's rest ratios, ends a few percent off: the model bends its trunk to compromise, and a
  // shorter lumbar segment at another flexion explains the same keypoints about as well, so
  // later passes do not undo it.
  ScaleEstimate first = estimateWith(model, keypoints, nullptr, options, true);
  std::map<std::string, double> total = first.body_scale;
  for (int pass = 1; pass < std::max(options.fit_passes, 1); ++pass) {
    const std::shared_ptr<const Model> current = loadScaledModel(model, total);
    SequenceFitOptions fit_options;
    fit_options.quiet = true;
    // One start from rest: the trunk's lengths are barely determined by the keypoints, and a
    // first frame won from a start with the limbs elsewhere can settle the trunk a few percent
    // differently, which the passes then keep.
    fit_options.multi_start = false;
    std::ostream silent(nullptr);
    const SequenceFit fit = fitSequence(*current, subset, fit_options, silent);
    const ScaleEstimate estimate = estimateWith(*current, subset, &fit.qpos, options);
    double change = 0;
    for (auto& [body, factor] : total) {
      factor *= estimate.body_scale.at(body);
      change = std::max(change, std::abs(estimate.body_scale.at(body) - 1));
    }
    if (change < 1e-4) break;
  }
  first.body_scale = total;
  setScaledLengths(model, first);
  return first;
}

ScaleEstimate estimateSegmentScales(const Model& model, const KeypointSequence& keypoints, const QposTrajectory& poses,
                                    const ScaleEstimateOptions& options) {
  if (poses.rows() != keypoints.frames || poses.cols() != model.mj->nq) {
    throw Error(keypoints.source + ": segment scales: the poses are " + std::to_string(poses.rows()) + " x " +
                std::to_string(poses.cols()) + ", expected frames x nq = " + std::to_string(keypoints.frames) + " x " +
                std::to_string(model.mj->nq));
  }
  return estimateWith(model, keypoints, &poses, options);
}

std::vector<double> restLinkLengths(const Model& model) {
  const mjModel* m = model.mj.get();
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mj_kinematics(m, d.get());
  std::vector<double> lengths;
  for (const SiteLink& link : model.local_links) {
    lengths.push_back((Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_to) -
                       Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_from))
                          .norm());
  }
  return lengths;
}

}  // namespace kinefit::internal
