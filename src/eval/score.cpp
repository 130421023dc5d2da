#include "eval/score.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "kinefit/error.hpp"
#include "eval/metrics.hpp"
#include "util/angles.hpp"
#include "util/npy.hpp"
#include "model/so3.hpp"
#include "util/text.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

namespace {

std::string bodyList(const Model& model) {
  std::vector<std::string> names;
  for (int b = 1; b < model.mj->nbody; ++b) names.push_back(model.bodyName(b));
  return nameList(names, names.size());
}

}  // namespace

RotationTrajectory bodyRotations(const Model& model, const QposTrajectory& qpos) {
  const mjModel* m = model.mj.get();
  if (qpos.cols() != m->nq) {
    throw Error("qpos has " + std::to_string(qpos.cols()) + " columns, model " + model.name + " has nq " +
                std::to_string(m->nq));
  }
  RotationTrajectory rotations;
  rotations.frames = static_cast<int>(qpos.rows());
  rotations.bodies = m->nbody - 1;
  rotations.data.resize(static_cast<size_t>(rotations.frames) * rotations.bodies * 9);
  Workspace ws(model);
  for (int f = 0; f < rotations.frames; ++f) {
    ws.qpos = qpos.row(f).transpose();
    updateKinematics(model, ws);
    // xmat is row-major 3x3 per body; body 0 is the world.
    std::copy(ws.data->xmat + 9, ws.data->xmat + 9 * m->nbody,
              rotations.data.begin() + static_cast<size_t>(f) * rotations.bodies * 9);
  }
  return rotations;
}

RotationTrajectory readRotationsFile(const std::string& path, const Model& model) {
  const NpyArray array = readNpy(path);
  const size_t bodies = static_cast<size_t>(model.mj->nbody - 1);
  if (array.shape.size() != 4 || array.shape[2] != 3 || array.shape[3] != 3) {
    throw Error(path + ": shape " + shapeText(array.shape) + ", expected (frames x " + std::to_string(bodies) +
                " x 3 x 3): every body's global rotation matrix");
  }
  if (array.shape[1] != bodies) {
    throw Error(path + ": has " + std::to_string(array.shape[1]) + " bodies per frame, model " + model.name + " has " +
                std::to_string(bodies) + " (every body but the world)");
  }
  if (array.shape[0] == 0) throw Error(path + ": has no frames");
  RotationTrajectory rotations;
  rotations.frames = static_cast<int>(array.shape[0]);
  rotations.bodies = static_cast<int>(bodies);
  rotations.data = array.data;
  for (int f = 0; f < rotations.frames; ++f) {
    for (int b = 0; b < rotations.bodies; ++b) {
      const RowMatrix3d r = rotations.at(f, b);
      const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      if (!(off < 1e-3) || !(r.determinant() > 0)) {
        throw Error(path + ": frame " + std::to_string(f) + ", body " + model.bodyName(b + 1) +
                    ": not a rotation matrix (|R^T R - I| = " + std::to_string(off) +
                    ", det = " + std::to_string(r.determinant()) + ")");
      }
    }
  }
  return rotations;
}

std::vector<int> resolveBodySet(const Model& model, const std::string& spec) {
  const mjModel* m = model.mj.get();
  const std::string text = trim(spec);
  if (text.empty() || text == "rotating") return rotatingBodies(model);
  std::vector<int> bodies;
  if (text == "all") {
    for (int b = 1; b < m->nbody; ++b) bodies.push_back(b);
    return bodies;
  }
  for (const std::string& name : splitCells(text, ',')) {
    if (name.empty()) throw Error("joint set '" + spec + "': empty body name in the list");
    const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
    if (id <= 0) {
      throw Error("joint set '" + spec + "': model " + model.name + " has no body '" + name +
                  "'; use rotating, all, or a comma list of: " + bodyList(model));
    }
    if (std::find(bodies.begin(), bodies.end(), id) != bodies.end()) {
      throw Error("joint set '" + spec + "': body '" + name + "' is listed twice");
    }
    bodies.push_back(id);
  }
  return bodies;
}

std::vector<int> parseFrameRange(const std::string& spec, int frames) {
  const std::string text = trim(spec);
  int begin = 0, end = frames;
  if (!text.empty()) {
    auto parse = [&](const std::string& part, int fallback) {
      if (part.empty()) return fallback;
      char* stop = nullptr;
      const long value = std::strtol(part.c_str(), &stop, 10);
      if (stop != part.c_str() + part.size() || value < 0) {
        throw Error("frames '" + spec + "': expected A:B with 0 <= A < B (0-based, B exclusive)");
      }
      return static_cast<int>(std::min<long>(value, std::numeric_limits<int>::max()));
    };
    const size_t colon = text.find(':');
    if (colon == std::string::npos) {
      begin = parse(text, 0);
      end = begin + 1;
    } else {
      begin = parse(trim(text.substr(0, colon)), 0);
      end = parse(trim(text.substr(colon + 1)), frames);
    }
    if (begin >= end || end > frames) {
      throw Error("frames '" + spec + "': the range must satisfy 0 <= A < B <= " + std::to_string(frames) +
                  " (the sequence has " + std::to_string(frames) + " frames, 0-based, B exclusive)");
    }
  }
  std::vector<int> list;
  for (int f = begin; f < end; ++f) list.push_back(f);
  return list;
}

std::vector<int> framesWhere(const std::vector<char>& mask) {
  std::vector<int> frames;
  for (size_t f = 0; f < mask.size(); ++f) {
    if (mask[f]) frames.push_back(static_cast<int>(f));
  }
  return frames;
}

Similarity umeyama(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target) {
  Similarity result;
  const Eigen::Index n = source.cols();
  if (n == 0 || target.cols() != n) return result;
  const Eigen::Vector3d mean_source = source.rowwise().mean();
  const Eigen::Vector3d mean_target = target.rowwise().mean();
  const Eigen::Matrix3Xd x = source.colwise() - mean_source;
  const Eigen::Matrix3Xd y = target.colwise() - mean_target;
  const double variance = x.squaredNorm() / n;
  result.translation = mean_target - mean_source;
  if (n < 3 || variance < 1e-300) return result;

  const Eigen::Matrix3d covariance = y * x.transpose() / n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Flip the smallest singular direction when U V^T would be a reflection.
  Eigen::Vector3d signs(1, 1, 1);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) signs[2] = -1;
  result.rotation = svd.matrixU() * signs.asDiagonal() * svd.matrixV().transpose();
  result.scale = svd.singularValues().dot(signs) / variance;
  result.translation = mean_target - result.scale * result.rotation * mean_source;
  return result;
}

double meanPointDistance(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  if (a.cols() == 0 || a.cols() != b.cols()) {
    throw Error("meanPointDistance: needs two equally long, non-empty point sets (" + std::to_string(a.cols()) +
                " and " + std::to_string(b.cols()) + ")");
  }
  return (a - b).colwise().norm().mean();
}

AngleScore scoreAngles(const RotationTrajectory& predicted, const RotationTrajectory& truth,
                       const std::vector<int>& bodies, const std::vector<int>& frames) {
  if (predicted.frames != truth.frames) {
    throw Error("score: the prediction has " + std::to_string(predicted.frames) + " frames, the truth " +
                std::to_string(truth.frames));
  }
  if (predicted.bodies != truth.bodies) {
    throw Error("score: the prediction has " + std::to_string(predicted.bodies) + " bodies, the truth " +
                std::to_string(truth.bodies) + "; is the truth of another model?");
  }
  for (int b : bodies) {
    if (b < 1 || b > truth.bodies) throw Error("score: body id " + std::to_string(b) + " is not a body of the model");
  }
  for (int f : frames) {
    if (f < 0 || f >= truth.frames) {
      throw Error("score: frame " + std::to_string(f) + " outside the " + std::to_string(truth.frames) + " frames");
    }
  }
  AngleScore score;
  score.per_body.assign(bodies.size(), 0.0);
  score.per_frame.assign(frames.size(), 0.0);
  if (bodies.empty() || frames.empty()) return score;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (size_t j = 0; j < bodies.size(); ++j) {
      const double angle = rotationAngle(predicted.at(frames[i], bodies[j] - 1), truth.at(frames[i], bodies[j] - 1));
      score.per_body[j] += angle / frames.size();
      score.per_frame[i] += angle / bodies.size();
    }
  }
  for (double e : score.per_body) score.mpjas += e / bodies.size();
  return score;
}

PositionScore scorePositions(const Model& model, const QposTrajectory& predicted, const KeypointSequence& keypoints,
                             const std::vector<int>& frames) {
  const int layout_keypoints = static_cast<int>(model.layout.keypoints.size());
  if (keypoints.keypoints != layout_keypoints) {
    throw Error("score: the keypoints have " + std::to_string(keypoints.keypoints) + " per frame, layout " +
                model.layout.name + " has " + std::to_string(layout_keypoints));
  }
  if (keypoints.frames != predicted.rows()) {
    throw Error("score: the keypoints have " + std::to_string(keypoints.frames) + " frames, the prediction " +
                std::to_string(predicted.rows()));
  }
  if (predicted.cols() != model.mj->nq) {
    throw Error("score: the prediction has " + std::to_string(predicted.cols()) + " columns, model " + model.name +
                " has nq " + std::to_string(model.mj->nq));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PositionScore score;
  Workspace ws(model);
  double pa_sum = 0, root_sum = 0;
  for (int f : frames) {
    if (f < 0 || f >= keypoints.frames) {
      throw Error("score: frame " + std::to_string(f) + " outside the " + std::to_string(keypoints.frames) + " frames");
    }
    ws.qpos = predicted.row(f).transpose();
    updateKinematics(model, ws);
    std::vector<int> used;
    for (int k = 0; k < layout_keypoints; ++k) {
      if (model.keypoint_site[k] >= 0 && keypoints.present(f, k)) used.push_back(k);
    }
    Eigen::Matrix3Xd sites(3, used.size()), points(3, used.size());
    for (size_t i = 0; i < used.size(); ++i) {
      sites.col(i) = Eigen::Map<const Eigen::Vector3d>(ws.data->site_xpos + 3 * model.keypoint_site[used[i]]);
      points.col(i) = keypoints.point(f, used[i]);
    }
    if (used.size() >= 3) {
      const Similarity s = umeyama(sites, points);
      const Eigen::Matrix3Xd aligned = (s.scale * s.rotation * sites).colwise() + s.translation;
      score.pa_per_frame.push_back(meanPointDistance(aligned, points));
      pa_sum += score.pa_per_frame.back();
    } else {
      score.pa_per_frame.push_back(nan);
      ++score.pa_frames_left_out;
    }
    if (!used.empty() && keypoints.present(f, model.root_keypoint) && model.keypoint_site[model.root_keypoint] >= 0) {
      const Eigen::Vector3d offset =
          keypoints.point(f, model.root_keypoint) -
          Eigen::Map<const Eigen::Vector3d>(ws.data->site_xpos + 3 * model.keypoint_site[model.root_keypoint]);
      score.root_per_frame.push_back(meanPointDistance(sites.colwise() + offset, points));
      root_sum += score.root_per_frame.back();
    } else {
      score.root_per_frame.push_back(nan);
      ++score.root_frames_left_out;
    }
  }
  const int pa_count = static_cast<int>(frames.size()) - score.pa_frames_left_out;
  const int root_count = static_cast<int>(frames.size()) - score.root_frames_left_out;
  score.pa_mpjpe = pa_count > 0 ? pa_sum / pa_count : nan;
  score.root_mpjpe = root_count > 0 ? root_sum / root_count : nan;
  return score;
}

Score scoreTrajectory(const Model& model, const QposTrajectory& predicted, const RotationTrajectory& truth,
                      const std::vector<int>& bodies, const std::vector<int>& frames,
                      const KeypointSequence* keypoints) {
  const mjModel* m = model.mj.get();
  if (predicted.cols() != m->nq) {
    throw Error("score: the prediction has " + std::to_string(predicted.cols()) + " columns, model " + model.name +
                " has nq " + std::to_string(m->nq));
  }
  if (truth.bodies != m->nbody - 1) {
    throw Error("score: the truth has " + std::to_string(truth.bodies) + " bodies per frame, model " + model.name +
                " has " + std::to_string(m->nbody - 1) + "; is it the truth of another model?");
  }
  if (truth.frames != predicted.rows()) {
    throw Error("score: the prediction has " + std::to_string(predicted.rows()) + " frames, the truth has " +
                std::to_string(truth.frames));
  }
  Score score;
  score.model = model.name;
  score.bodies = bodies;
  for (int b : bodies) score.body_names.push_back(model.bodyName(b));
  score.frames = frames;
  if (score.frames.empty()) {
    for (int f = 0; f < truth.frames; ++f) score.frames.push_back(f);
  }
  score.angles = scoreAngles(bodyRotations(model, predicted), truth, bodies, score.frames);
  if (keypoints) {
    score.has_positions = true;
    score.positions = scorePositions(model, predicted, *keypoints, score.frames);
  }
  return score;
}

nlohmann::json scoreJson(const Score& score) {
  // JSON has no NaN; frames left out of a mean are null.
  auto number = [](double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); };
  nlohmann::json bodies = nlohmann::json::array();
  for (size_t i = 0; i < score.bodies.size(); ++i) {
    bodies.push_back({{"name", score.body_names[i]},
                      {"id", score.bodies[i]},
                      {"mpjas_rad", score.angles.per_body[i]},
                      {"mpjas_deg", degrees(score.angles.per_body[i])}});
  }
  nlohmann::json json = {{"model", score.model},
                         {"frames", score.frames},
                         {"bodies", bodies},
                         {"mpjas_rad", score.angles.mpjas},
                         {"mpjas_deg", degrees(score.angles.mpjas)},
                         {"per_frame_mpjas_rad", score.angles.per_frame}};
  if (score.has_positions) {
    nlohmann::json pa = nlohmann::json::array(), root = nlohmann::json::array();
    for (double v : score.positions.pa_per_frame) pa.push_back(number(v));
    for (double v : score.positions.root_per_frame) root.push_back(number(v));
    json["positions"] = {{"pa_mpjpe", number(score.positions.pa_mpjpe)},
                         {"root_mpjpe", number(score.positions.root_mpjpe)},
                         {"units", "keypoint units"},
                         {"pa_frames_left_out", score.positions.pa_frames_left_out},
                         {"root_frames_left_out", score.positions.root_frames_left_out},
                         {"per_frame_pa_mpjpe", pa},
                         {"per_frame_root_mpjpe", root}};
  }
  return json;
}

std::string scoreTable(const Score& score) {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "MPJAS of %s over %zu bodies and %zu frames\n\n", score.model.c_str(),
                score.bodies.size(), score.frames.size());
  text += line;
  text += "| body | MPJAS [rad] | MPJAS [deg] |\n|---|---:|---:|\n";
  for (size_t i = 0; i < score.bodies.size(); ++i) {
    std::snprintf(line, sizeof line, "| %s | %.4f | %.2f |\n", score.body_names[i].c_str(), score.angles.per_body[i],
                  degrees(score.angles.per_body[i]));
    text += line;
  }
  std::snprintf(line, sizeof line, "| **overall** | **%.4f** | **%.2f** |\n", score.angles.mpjas,
                degrees(score.angles.mpjas));
  text += line;
  if (score.has_positions) {
    const PositionScore& p = score.positions;
    std::snprintf(line, sizeof line,
                  "\nPA-MPJPE (per-frame similarity alignment of the mapped sites, keypoint units): %.4f"
                  " (%d frames left out)\nMPJPE after root translation only: %.4f (%d frames left out)\n",
                  p.pa_mpjpe, p.pa_frames_left_out, p.root_mpjpe, p.root_frames_left_out);
    text += line;
  }
  return text;
}

}  // namespace kinefit::internal
