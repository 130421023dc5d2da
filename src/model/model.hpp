// Layer model/: the immutable Model (the loaded MJCF, its keypoint layout, the fit's variables)
// and the per-thread Workspace, kinematics and rotation maths, MJCF scaling, MuJoCo's error
// handlers. May include util/ and include/kinefit/.
//
// The immutable description a fit works with: a loaded MJCF model, the keypoint layout resolved
// onto its sites, the optimisation variables and their bounds. Built once, shared by threads;
// everything mutable lives in a Workspace.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "model/layout.hpp"

namespace kinefit::internal {

// A link vector with every name resolved: model site ids and keypoint indices.
struct SiteLink {
  int site_from = 0;
  int site_to = 0;
  int keypoint_from = 0;
  int keypoint_to = 0;
  // A bone of the keypoint tree: the first local link that reaches its keypoint_to (which is not
  // the root keypoint) from another keypoint, and any other link, local or global, between the
  // same two keypoints. A bone's direction does not depend on any bone's length; the other
  // links' (a shoulder-to-shoulder link, the root-to-limb links) tilt when a lifter estimates a
  // bone longer or shorter (ResidualOptions::unsteady_link_weight). Only the first one makes
  // the keypoint tree (keypointTree).
  bool bone = false;
  // Whether a bend joint (ScalarJoint::bend: a knee, an elbow) turns this link, as it turns the
  // shin and the forearm: its direction jumps where the limb snaps straight. From the kinematics
  // at qpos0 with each bend joint moved by 0.1 rad, when the model is loaded.
  bool turned_by_bend = false;
  // A bridge over these keypoints (-1: none; a link of the layout has none): it joins two
  // keypoints two or three bones apart in the keypoint tree whose sites lie along one chain of
  // bodies (hip to ankle over the knee; pelvis to ankle over the hip and the knee) and counts
  // only in frames that miss every keypoint between them, where it still shows where the limb
  // points.
  std::array<int, 2> over = {-1, -1};
  bool bridge() const { return over[0] >= 0; }
};

// One scalar (hinge or slide) joint the fit drives.
struct ScalarJoint {
  int joint = 0;  // MuJoCo joint id
  int qpos = 0;   // address in qpos
  int dof = 0;    // address in qvel / Jacobian columns
  double lower = 0, upper = 0;  // range (rad or m); +-inf when the joint is not limited
  // Straightens a limb at zero (knee, elbow): at the rest pose the parent joint, this joint and
  // the next joint down the chain are collinear and the hinge axis is perpendicular to that
  // line, and zero lies within 10% of the range from one end (knee -5..135 deg; not hip flexion
  // -30..120, not the shoulder, whose upper arm is not in line with the clavicle). At zero the
  // limb is extended and its twist is invisible. Decided once when the model is loaded.
  bool bend = false;
};

struct Model {
  std::string mjcf_path;
  std::string name;  // <mujoco model=...>
  std::shared_ptr<const mjModel> mj;

  Layout layout;
  LayoutMapping mapping;          // the layout's mapping chosen for this model
  std::vector<int> keypoint_site; // per keypoint: site id, or -1 when the layout leaves it unmapped
  // The layout's local links, then the bridges derived from them (SiteLink::over).
  std::vector<SiteLink> local_links;
  size_t layout_local_links = 0;  // how many of local_links the layout gives
  std::vector<SiteLink> global_links;
  std::vector<int> link_sites;    // distinct sites used by any link, for Jacobians
  // linkKinematics can place link_sites (link_kinematics.hpp): the fast solver's evaluations
  // then skip the geoms, other sites and inertial frames that mj_kinematics also places.
  bool link_kinematics = false;
  int root_keypoint = 0;
  int root_site = 0;

  // The root's free joint: translation at qpos[root_qpos..+2], quaternion (w x y z) at
  // qpos[root_qpos+3..+6]; its angular velocity (body frame) is dofs root_dof+3..+5.
  int root_body = 0;
  int root_joint = 0;
  int root_qpos = 0;
  int root_dof = 0;
  std::vector<ScalarJoint> scalar_joints;  // every hinge and slide, in MuJoCo's joint order
  // Indices into scalar_joints of the joints the layout's links can see (observableJoints in
  // synthetic.hpp), found once at load: each search clears a fresh mjData (12 MB here).
  std::vector<int> observable_joints;

  // Fit variables: 3 root rotation components (a rotation vector applied in the root body frame
  // to the starting orientation), then one per scalar joint (its qpos value).
  int variableCount() const { return 3 + static_cast<int>(scalar_joints.size()); }

  // Column names of one qpos row: the free joint as <name>_x _y _z _qw _qx _qy _qz, every other
  // joint by its MJCF name.
  std::vector<std::string> qposNames() const;

  // Name of a site, body or joint by id (for messages and reports).
  std::string siteName(int id) const;
  std::string bodyName(int id) const;
  std::string jointName(int id) const;
};

// Loads an MJCF file and resolves the layout onto it. The mapping chosen is the one whose model
// attribute equals the MJCF model name, or else the first whose sites all exist (so a scene that
// includes a model works). Throws kinefit::Error with MuJoCo's message for a rejected MJCF, and a
// message listing the model's sites when the layout names sites the model lacks.
std::shared_ptr<const Model> loadModel(const std::string& mjcf_path, const Layout& layout);

// The same for a loaded MJCF (mjcf_path is for messages): resolves layout onto mj.
std::shared_ptr<const Model> modelWithLayout(std::shared_ptr<const mjModel> mj, const std::string& mjcf_path,
                                             const Layout& layout);

// Loads a model and a layout as the commands take them: a path or shipped file name for the MJCF
// (resolveDataPath), a shipped layout name or an XML path (findLayout).
std::shared_ptr<const Model> loadModelAndLayout(const std::string& model_path, const std::string& layout_name);

// Loads just the MJCF (no layout), e.g. for `kinefit inspect`. Throws kinefit::Error.
std::shared_ptr<const mjModel> loadMjcf(const std::string& mjcf_path);

// A Model with just the MJCF (no layout, links or root data), for checking a trajectory of a
// model without keypoints.
std::shared_ptr<const Model> modelWithoutLayout(std::shared_ptr<const mjModel> mj, const std::string& mjcf_path);

// Whether body lies in the subtree of top (top itself included; every body is in the world's).
bool inBodySubtree(const mjModel* m, int body, int top);

}  // namespace kinefit::internal
