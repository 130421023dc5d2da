#include "sequence_fit.hpp"

#include <algorithm>

#include "error.hpp"
#include "progress.hpp"
#include "root_alignment.hpp"
#include "workspace.hpp"

namespace kinefit {

double estimateKeypointScale(const Model& model, const KeypointSequence& keypoints) {
  const mjModel* m = model.mj.get();
  mjData* d = mj_makeData(m);
  mj_kinematics(m, d);
  double model_sum = 0, keypoint_sum = 0;
  std::vector<double> lengths;
  for (const SiteLink& link : model.local_links) {
    // A link that points a model site at another keypoint's site (a layout override) has no
    // length in common with its keypoints.
    if (link.site_from != model.keypoint_site[link.keypoint_from] ||
        link.site_to != model.keypoint_site[link.keypoint_to]) {
      continue;
    }
    lengths.clear();
    for (int f = 0; f < keypoints.frames; ++f) {
      if (keypoints.present(f, link.keypoint_from) && keypoints.present(f, link.keypoint_to)) {
        lengths.push_back((keypoints.point(f, link.keypoint_to) - keypoints.point(f, link.keypoint_from)).norm());
      }
    }
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    keypoint_sum += lengths[lengths.size() / 2];
    const Eigen::Map<const Eigen::Vector3d> a(d->site_xpos + 3 * link.site_from);
    const Eigen::Map<const Eigen::Vector3d> b(d->site_xpos + 3 * link.site_to);
    model_sum += (b - a).norm();
  }
  mj_deleteData(d);
  return keypoint_sum > 0 ? model_sum / keypoint_sum : 1.0;
}

void placeRoot(const Model& model, Workspace& ws, const Eigen::Vector3d& target, Eigen::VectorXd* qpos) {
  ws.qpos = *qpos;
  updateKinematics(model, ws);
  const Eigen::Map<const Eigen::Vector3d> site(ws.data->site_xpos + 3 * model.root_site);
  qpos->segment<3>(model.root_qpos) += target - site;
}

SequenceFit fitSequence(const Model& model, const KeypointSequence& keypoints,
                        const SequenceFitOptions& options, std::ostream& log) {
  const mjModel* m = model.mj.get();
  if (keypoints.keypoints != static_cast<int>(model.layout.keypoints.size())) {
    throw Error(keypoints.source + ": has " + std::to_string(keypoints.keypoints) +
                " keypoints per frame, layout '" + model.layout.name + "' has " +
                std::to_string(model.layout.keypoints.size()));
  }
  SequenceFit fit;
  fit.qpos.resize(keypoints.frames, m->nq);
  fit.frames.resize(keypoints.frames);
  fit.scale = options.scale > 0 ? options.scale : estimateKeypointScale(model, keypoints);

  Workspace ws(model);
  FrameTargets targets;
  Eigen::VectorXd previous = options.initial_qpos.size() == m->nq
                                 ? options.initial_qpos
                                 : Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq));
  const bool from_rest = options.initial_qpos.size() != m->nq;
  bool aligned = false;
  Eigen::VectorXd solved(m->nq);
  Progress progress("fit", keypoints.frames, options.quiet, log);
  for (int f = 0; f < keypoints.frames; ++f) {
    observedTargets(model, keypoints, f, &targets);
    FrameReport& report = fit.frames[f];
    report.links = targets.local_count + targets.global_count;
    // Starting from the rest pose, the root may face any way: turn it towards the keypoints
    // first, or the fit can settle in a local minimum facing the wrong way.
    if (from_rest && !aligned && !targets.empty()) {
      alignRootOrientation(model, ws, keypoints, f, &previous);
      aligned = true;
    }
    report.fit = fitFrame(model, ws, targets, previous, options.frame, &solved);
    if (targets.empty()) fit.empty_frames.push_back(f);
    if (keypoints.present(f, model.root_keypoint)) {
      placeRoot(model, ws, fit.scale * Eigen::Vector3d(keypoints.point(f, model.root_keypoint)), &solved);
    }
    fit.qpos.row(f) = solved.transpose();
    previous = solved;
    progress.update(f + 1);
  }
  if (static_cast<int>(fit.empty_frames.size()) == keypoints.frames) {
    throw Error(keypoints.source + ": no frame has enough keypoints to fit (every frame lacks the pairs of layout '" +
                model.layout.name + "' that make its link vectors)");
  }
  progress.finish();
  fit.seconds = progress.elapsedSeconds();
  return fit;
}

}  // namespace kinefit
