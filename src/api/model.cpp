// kinefit::Model and the other entry points of kinefit/model.hpp.
#include "kinefit/model.hpp"

#include <limits>

#include "io/initial_pose.hpp"
#include "kinefit/error.hpp"
#include "model/inspect.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/paths.hpp"

namespace kinefit {

Model::Model(std::shared_ptr<const internal::Model> impl) : impl_(std::move(impl)) {
  if (!impl_) throw Error("kinefit::Model: no model");
}

Model Model::load(const std::string& mjcf, const std::string& layout) {
  if (layout.empty()) {
    const std::string path = internal::resolveDataPath(mjcf);
    return Model(internal::modelWithoutLayout(internal::loadMjcf(path), path));
  }
  return Model(internal::loadModelAndLayout(mjcf, layout));
}

const std::string& Model::path() const { return impl_->mjcf_path; }
const std::string& Model::name() const { return impl_->name; }
bool Model::hasLayout() const { return !impl_->layout.keypoints.empty(); }
const std::string& Model::layoutName() const { return impl_->layout.name; }
int Model::nq() const { return impl_->mj->nq; }
std::vector<std::string> Model::qposNames() const { return impl_->qposNames(); }
std::vector<std::string> Model::keypointNames() const { return impl_->layout.inputNames(); }
std::vector<std::string> Model::virtualKeypointNames() const {
  const std::vector<std::string>& all = impl_->layout.keypoints;
  return std::vector<std::string>(all.begin() + impl_->layout.input_keypoints, all.end());
}
const mjModel* Model::mujoco() const { return impl_->mj.get(); }

std::vector<JointInfo> Model::joints() const {
  const mjModel* m = impl_->mj.get();
  std::vector<JointInfo> joints;
  for (int j = 0; j < m->njnt; ++j) {
    JointInfo info;
    info.name = impl_->jointName(j);
    const int type = m->jnt_type[j];
    info.type = type == mjJNT_FREE ? "free" : type == mjJNT_SLIDE ? "slide" : type == mjJNT_BALL ? "ball" : "hinge";
    info.qpos = m->jnt_qposadr[j];
    info.qpos_size = type == mjJNT_FREE ? 7 : type == mjJNT_BALL ? 4 : 1;
    info.limited = m->jnt_limited[j] != 0;
    info.lower = info.limited ? m->jnt_range[2 * j] : -std::numeric_limits<double>::infinity();
    info.upper = info.limited ? m->jnt_range[2 * j + 1] : std::numeric_limits<double>::infinity();
    joints.push_back(info);
  }
  return joints;
}

std::string describeModel(const std::string& mjcf, const std::string& layout) {
  const std::string path = internal::resolveDataPath(mjcf);
  const auto mj = internal::loadMjcf(path);
  if (layout.empty()) return internal::describeModel(mj.get(), path, nullptr);
  const internal::Layout resolved = internal::findLayout(layout, internal::modelsDirectory());
  return internal::describeModel(mj.get(), path, &resolved);
}

Eigen::VectorXd readInitialPose(const Model& model, const std::string& spec) {
  return internal::readInitialPose(model.impl(), spec);
}

const char* version() { return KINEFIT_VERSION; }

}  // namespace kinefit
