#include "model/model.hpp"

#include "model/link_kinematics.hpp"
#include "model/mujoco_errors.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>

#include "kinefit/error.hpp"
#include "util/paths.hpp"
#include "model/observable_joints.hpp"

namespace kinefit::internal {

std::shared_ptr<const mjModel> loadMjcf(const std::string& mjcf_path) {
  ensureMujocoErrorHandlers();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mjcf_path, ec)) {
    throw Error(mjcf_path + ": MJCF file not found");
  }
  char message[1024] = "";
  mjModel* m = nullptr;
  {
    // MuJoCo's XML loader keeps the last parsed model in a global (for mj_saveLastXML), so
    // threads that each load a model (kinefit fit with several inputs) take turns.
    static std::mutex loader;
    std::lock_guard<std::mutex> lock(loader);
    m = mj_loadXML(mjcf_path.c_str(), nullptr, message, sizeof message);
  }
  if (!m) {
    // MuJoCo's message spans lines ("Error: ...\nElement 'joint', line 3"); keep it to one.
    std::string text = message;
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (char& c : text) {
      if (c == '\n') c = ';';
    }
    throw Error(mjcf_path + ": MuJoCo rejected the model: " + text);
  }
  return std::shared_ptr<const mjModel>(m, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); });
}

namespace {

std::string objectName(const mjModel* m, mjtObj type, int id) {
  const char* name = mj_id2name(m, type, id);
  return name ? name : std::string();
}

std::string siteList(const mjModel* m) {
  std::string list;
  for (int i = 0; i < m->nsite; ++i) list += (i ? ", " : "") + objectName(m, mjOBJ_SITE, i);
  return list.empty() ? "(none)" : list;
}

std::vector<std::string> missingSites(const mjModel* m, const LayoutMapping& mapping) {
  std::vector<std::string> missing;
  auto check = [&](const std::string& site) {
    if (!site.empty() && mj_name2id(m, mjOBJ_SITE, site.c_str()) < 0 &&
        std::find(missing.begin(), missing.end(), site) == missing.end()) {
      missing.push_back(site);
    }
  };
  for (const auto& site : mapping.keypoint_site) check(site);
  for (const auto* links : {&mapping.local_links, &mapping.global_links}) {
    for (const auto& link : *links) {
      check(link.site_from);
      check(link.site_to);
    }
  }
  return missing;
}

const LayoutMapping& chooseMapping(const mjModel* m, const std::string& model_name,
                                   const std::string& mjcf_path, const Layout& layout) {
  for (const auto& mapping : layout.mappings) {
    if (mapping.model == model_name) {
      auto missing = missingSites(m, mapping);
      if (!missing.empty()) {
        std::string names;
        for (const auto& s : missing) names += (names.empty() ? "" : ", ") + s;
        throw Error(layout.path + ": mapping '" + mapping.model + "' names sites that " +
                    mjcf_path + " lacks: " + names + "; the model's sites are: " + siteList(m));
      }
      return mapping;
    }
  }
  for (const auto& mapping : layout.mappings) {
    if (missingSites(m, mapping).empty()) return mapping;
  }
  std::string mappings;
  for (const auto& mapping : layout.mappings) mappings += (mappings.empty() ? "" : ", ") + mapping.model;
  throw Error(layout.path + ": no mapping fits model '" + model_name + "' (" + mjcf_path +
              "): the layout maps onto " + mappings +
              ", and every one names sites this model lacks; the model's sites are: " + siteList(m));
}

// Bridges between every two keypoints two or three bones apart in the keypoint tree (bone_parent),
// from one's site to the other's, unless some link already joins them or their sites lie on two
// branches of the body tree (a knee and the spine): such a link would couple the branches and cost
// every frame's system its tree-sparse factorisation (FastScratch::tree_sparse).
void addBridges(const std::vector<int>& bone_parent, Model* model) {
  const mjModel* m = model->mj.get();
  auto oneChain = [m](int site_a, int site_b) {
    const int a = m->site_bodyid[site_a], b = m->site_bodyid[site_b];
    return inBodySubtree(m, b, a) || inBodySubtree(m, a, b);
  };
  const int count = static_cast<int>(bone_parent.size());
  std::vector<std::vector<int>> neighbours(count);
  for (int k = 0; k < count; ++k) {
    if (bone_parent[k] < 0) continue;
    neighbours[k].push_back(bone_parent[k]);
    neighbours[bone_parent[k]].push_back(k);
  }
  auto linked = [&](int a, int c) {
    for (const auto* links : {&model->local_links, &model->global_links}) {
      for (const SiteLink& link : *links) {
        if ((link.keypoint_from == a && link.keypoint_to == c) || (link.keypoint_from == c && link.keypoint_to == a)) {
          return true;
        }
      }
    }
    return false;
  };
  auto add = [&](int a, int c, std::array<int, 2> over) {
    if (c <= a || model->keypoint_site[a] < 0 || model->keypoint_site[c] < 0 || linked(a, c)) return;
    if (!oneChain(model->keypoint_site[a], model->keypoint_site[c])) return;
    SiteLink bridge;
    bridge.site_from = model->keypoint_site[a];
    bridge.site_to = model->keypoint_site[c];
    bridge.keypoint_from = a;
    bridge.keypoint_to = c;
    bridge.over = over;
    model->local_links.push_back(bridge);
  };
  // Paths a - k - c and a - k - l - c of distinct keypoints (a tree has one path between two).
  for (int a = 0; a < count; ++a) {
    for (int k : neighbours[a]) {
      for (int c : neighbours[k]) {
        if (c == a) continue;
        add(a, c, {k, -1});
        for (int d : neighbours[c]) {
          if (d != k) add(a, d, {k, c});
        }
      }
    }
  }
}

SiteLink resolveLink(const mjModel* m, const LayoutLink& link) {
  SiteLink resolved;
  resolved.site_from = mj_name2id(m, mjOBJ_SITE, link.site_from.c_str());
  resolved.site_to = mj_name2id(m, mjOBJ_SITE, link.site_to.c_str());
  resolved.keypoint_from = link.keypoint_from;
  resolved.keypoint_to = link.keypoint_to;
  return resolved;
}

void findRootJoint(const mjModel* m, const std::string& mjcf_path, Model& model) {
  int free_joints = 0;
  for (int j = 0; j < m->njnt; ++j) {
    const int type = m->jnt_type[j];
    if (type == mjJNT_FREE) {
      if (free_joints++ == 0) {
        model.root_joint = j;
        model.root_body = m->jnt_bodyid[j];
        model.root_qpos = m->jnt_qposadr[j];
        model.root_dof = m->jnt_dofadr[j];
      }
    } else if (type == mjJNT_BALL) {
      throw Error(mjcf_path + ": joint '" + objectName(m, mjOBJ_JOINT, j) +
                  "' is a ball joint; kinefit fits hinge and slide joints (use up to three hinges)");
    } else {
      ScalarJoint sj;
      sj.joint = j;
      sj.qpos = m->jnt_qposadr[j];
      sj.dof = m->jnt_dofadr[j];
      const double inf = std::numeric_limits<double>::infinity();
      sj.lower = m->jnt_limited[j] ? m->jnt_range[2 * j] : -inf;
      sj.upper = m->jnt_limited[j] ? m->jnt_range[2 * j + 1] : inf;
      model.scalar_joints.push_back(sj);
    }
  }
  if (free_joints != 1) {
    throw Error(mjcf_path + ": expected exactly one free joint (on the root body of the humanoid), found " +
                std::to_string(free_joints));
  }
}

// SiteLink::turned_by_bend: the local links whose direction changes when one bend joint moves
// by 0.1 rad from qpos0 (after markBendJoints).
void markLinksTurnedByBends(Model* model) {
  const mjModel* m = model->mj.get();
  mjData* d = mj_makeData(m);
  auto directions = [&]() {
    mj_kinematics(m, d);
    std::vector<Eigen::Vector3d> units;
    for (const SiteLink& link : model->local_links) {
      const Eigen::Vector3d v = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_to) -
                                Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * link.site_from);
      units.push_back(v.norm() > 1e-12 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero());
    }
    return units;
  };
  const std::vector<Eigen::Vector3d> at_rest = directions();
  for (const ScalarJoint& joint : model->scalar_joints) {
    if (!joint.bend) continue;
    const double rest = m->qpos0[joint.qpos];
    d->qpos[joint.qpos] = rest + (joint.upper > rest + 0.1 ? 0.1 : -0.1);
    const std::vector<Eigen::Vector3d> moved = directions();
    d->qpos[joint.qpos] = rest;
    for (size_t i = 0; i < moved.size(); ++i) {
      if ((moved[i] - at_rest[i]).norm() > 1e-6) model->local_links[i].turned_by_bend = true;
    }
  }
  mj_deleteData(d);
}

// The bend joints (ScalarJoint::bend), from the rest pose's geometry. Once per model:
// an mjData costs megabytes to clear, and the fits ask for every joint of every sequence.
void markBendJoints(Model* model) {
  const mjModel* m = model->mj.get();
  mjData* d = mj_makeData(m);
  mj_kinematics(m, d);
  using V = Eigen::Map<const Eigen::Vector3d>;
  for (ScalarJoint& joint : model->scalar_joints) {
    joint.bend = false;
    if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) || !(joint.upper > joint.lower)) continue;
    if (joint.lower > 0 || joint.upper < 0) continue;  // zero outside the range: never straight
    const double width = joint.upper - joint.lower;
    if (-joint.lower > 0.1 * width && joint.upper > 0.1 * width) continue;
    if (m->jnt_type[joint.joint] != mjJNT_HINGE) continue;
    const int body = m->jnt_bodyid[joint.joint];
    int child = -1;
    for (int b = body + 1; b < m->nbody && child < 0; ++b) {
      if (m->body_parentid[b] == body) child = b;
    }
    if (child < 0) continue;
    const Eigen::Vector3d a = V(d->xpos + 3 * m->body_parentid[body]);
    const Eigen::Vector3d p = V(d->xpos + 3 * body);
    const Eigen::Vector3d c = V(d->xpos + 3 * child);
    const Eigen::Vector3d axis = V(d->xaxis + 3 * joint.joint);
    const Eigen::Vector3d upper = p - a, lower = c - p;
    if (upper.norm() < 1e-6 || lower.norm() < 1e-6) continue;
    const bool collinear = upper.normalized().dot(lower.normalized()) > std::cos(10 * M_PI / 180);
    const bool perpendicular = std::abs(axis.normalized().dot((c - a).normalized())) < std::sin(10 * M_PI / 180);
    joint.bend = collinear && perpendicular;
  }
  mj_deleteData(d);
}

}  // namespace

std::vector<std::string> Model::qposNames() const {
  const mjModel* m = mj.get();
  std::vector<std::string> names(m->nq);
  for (int j = 0; j < m->njnt; ++j) {
    const std::string name = objectName(m, mjOBJ_JOINT, j);
    const int adr = m->jnt_qposadr[j];
    if (m->jnt_type[j] == mjJNT_FREE) {
      const char* suffix[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
      for (int k = 0; k < 7; ++k) names[adr + k] = (name.empty() ? "root" : name) + "_" + suffix[k];
    } else {
      names[adr] = name.empty() ? "joint" + std::to_string(j) : name;
    }
  }
  return names;
}

std::string Model::siteName(int id) const { return objectName(mj.get(), mjOBJ_SITE, id); }
std::string Model::bodyName(int id) const { return objectName(mj.get(), mjOBJ_BODY, id); }
std::string Model::jointName(int id) const { return objectName(mj.get(), mjOBJ_JOINT, id); }

std::shared_ptr<const Model> loadModelAndLayout(const std::string& model_path, const std::string& layout_name) {
  const Layout layout = findLayout(layout_name, modelsDirectory());
  return loadModel(resolveDataPath(model_path), layout);
}

std::shared_ptr<const Model> modelWithoutLayout(std::shared_ptr<const mjModel> mj, const std::string& mjcf_path) {
  auto model = std::make_shared<Model>();
  model->mjcf_path = mjcf_path;
  model->name = mj->names ? std::string(mj->names) : std::string();
  model->mj = std::move(mj);
  return model;
}

std::shared_ptr<const Model> loadModel(const std::string& mjcf_path, const Layout& layout) {
  return modelWithLayout(loadMjcf(mjcf_path), mjcf_path, layout);
}

std::shared_ptr<const Model> modelWithLayout(std::shared_ptr<const mjModel> mj, const std::string& mjcf_path,
                                             const Layout& layout) {
  auto model = std::make_shared<Model>();
  model->mjcf_path = mjcf_path;
  model->mj = std::move(mj);
  const mjModel* m = model->mj.get();
  model->name = m->names ? std::string(m->names) : std::string();
  findRootJoint(m, mjcf_path, *model);
  markBendJoints(model.get());

  model->layout = layout;
  model->mapping = chooseMapping(m, model->name, mjcf_path, layout);
  const LayoutMapping& mapping = model->mapping;
  model->keypoint_site.assign(layout.keypoints.size(), -1);
  for (size_t k = 0; k < layout.keypoints.size(); ++k) {
    if (!mapping.keypoint_site[k].empty()) {
      model->keypoint_site[k] = mj_name2id(m, mjOBJ_SITE, mapping.keypoint_site[k].c_str());
    }
  }
  for (const auto& link : mapping.local_links) model->local_links.push_back(resolveLink(m, link));
  for (const auto& link : mapping.global_links) model->global_links.push_back(resolveLink(m, link));
  model->root_keypoint = layout.keypointIndex(mapping.root_keypoint);
  // The keypoint tree: each keypoint's parent is the start of the first local link reaching it.
  std::vector<int> bone_parent(layout.keypoints.size(), -1);
  for (const SiteLink& link : model->local_links) {
    const int k = link.keypoint_to;
    if (k != model->root_keypoint && link.keypoint_from != k && bone_parent[k] < 0) bone_parent[k] = link.keypoint_from;
  }
  // Every link along it is a bone, also a second one between the same two keypoints (the paper's
  // chain pairs the pelvis with the spine keypoint twice, once per site): same keypoint direction.
  for (auto* links : {&model->local_links, &model->global_links}) {
    for (SiteLink& link : *links) link.bone = bone_parent[link.keypoint_to] == link.keypoint_from;
  }
  model->layout_local_links = model->local_links.size();
  addBridges(bone_parent, model.get());
  markLinksTurnedByBends(model.get());
  for (const auto* links : {&model->local_links, &model->global_links}) {
    for (const auto& link : *links) {
      for (int site : {link.site_from, link.site_to}) {
        if (std::find(model->link_sites.begin(), model->link_sites.end(), site) == model->link_sites.end()) {
          model->link_sites.push_back(site);
        }
      }
    }
  }
  model->root_site = model->keypoint_site[model->root_keypoint];
  model->observable_joints = observableJoints(*model);
  model->link_kinematics = supportsLinkKinematics(model->mj.get());
  return model;
}

bool inBodySubtree(const mjModel* m, int body, int top) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == top) return true;
  }
  return top == 0;
}

}  // namespace kinefit::internal
