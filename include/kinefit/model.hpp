// The humanoid a fit drives: an MJCF model with a keypoint layout resolved onto its sites.
// Immutable once loaded and cheap to copy (copies share the loaded data), so threads may share
// one; everything a fit changes lives in its own workspaces.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace kinefit {

namespace internal {
struct Model;
}

// One MJCF joint as a qpos row holds it.
struct JointInfo {
  std::string name;
  std::string type;        // "free", "hinge" or "slide"
  int qpos = 0;            // first address in a qpos row
  int qpos_size = 1;       // 7 for the free joint (x y z, quaternion w x y z), else 1
  bool limited = false;
  double lower = 0, upper = 0;  // the range [rad, m for slides] when limited
};

class Model {
 public:
  // Loads an MJCF file and resolves a keypoint layout onto it. mjcf is a path, or a shipped file
  // such as "mjcf/humanoid.xml" (found from any folder: the current one, the source tree, the
  // installed share/kinefit). layout is a shipped layout name ("h36m17", "coco17", "body25") or
  // a layout XML path; empty loads the MJCF alone (enough for validate without keypoints).
  // Throws kinefit::Error with MuJoCo's message for a rejected MJCF, and one listing the model's
  // sites when the layout names a site the model lacks.
  static Model load(const std::string& mjcf, const std::string& layout = "h36m17");

  const std::string& path() const;        // the MJCF file loaded
  const std::string& name() const;        // <mujoco model="...">
  bool hasLayout() const;
  const std::string& layoutName() const;  // empty without a layout
  int nq() const;
  // Column names of a qpos row: the free joint as <name>_x _y _z _qw _qx _qy _qz, every other
  // joint by its MJCF name (qpos.csv's header after frame,time).
  std::vector<std::string> qposNames() const;
  std::vector<JointInfo> joints() const;  // every joint, in qpos order
  // The layout's keypoints as a file holds them (input order; not its virtual keypoints).
  std::vector<std::string> keypointNames() const;
  // The keypoints the layout computes from those (<virtual>), which a prepared sequence adds after them.
  std::vector<std::string> virtualKeypointNames() const;
  const mjModel* mujoco() const;          // MuJoCo's model, owned by this one

  // For the library's own implementation.
  explicit Model(std::shared_ptr<const internal::Model> impl);
  const internal::Model& impl() const { return *impl_; }
  const std::shared_ptr<const internal::Model>& shared() const { return impl_; }

 private:
  std::shared_ptr<const internal::Model> impl_;
};

// `kinefit inspect`: bodies, joints with ranges, sites and sizes of an MJCF file; with a layout,
// which keypoint maps to which site and which names the model lacks (reported, not thrown).
std::string describeModel(const std::string& mjcf, const std::string& layout = "");

// A starting pose (nq) for FitOptions::initial_qpos, tried in this order: "file.xml#name" (a key
// of a MuJoCo keyframe file), an existing .npy / .csv qpos file (its first frame) or .xml (its
// first key), the name of a <key> of the model itself ("rest", "tpose"). The root quaternion is
// normalised. Throws kinefit::Error for a joint outside its range or another nq.
Eigen::VectorXd readInitialPose(const Model& model, const std::string& spec);

}  // namespace kinefit
