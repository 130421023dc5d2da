#include "io/initial_pose.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "kinefit/error.hpp"
#include "io/qpos_file.hpp"
#include "util/text.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

namespace {

bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string modelKeyframes(const mjModel* m) {
  std::string names;
  for (int k = 0; k < m->nkey; ++k) {
    const char* name = mj_id2name(m, mjOBJ_KEY, k);
    names += (k ? ", " : "") + (name ? std::string(name) : "(unnamed key " + std::to_string(k) + ")");
  }
  return names.empty() ? "(none)" : names;
}

// The qpos of one <key> of a keyframe file: the one called name, or the first when name is empty.
Eigen::VectorXd keyFromFile(const Model& model, const std::string& path, const std::string& name) {
  tinyxml2::XMLDocument document;
  if (document.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw Error(path + ": not readable XML: " + std::string(document.ErrorStr() ? document.ErrorStr() : "?"));
  }
  const tinyxml2::XMLElement* root = document.FirstChildElement("mujoco");
  if (!root) throw Error(path + ": expected a <mujoco> root element holding <keyframe><key .../></keyframe>");
  const tinyxml2::XMLElement* chosen = nullptr;
  std::vector<std::string> names;
  for (const auto* frame = root->FirstChildElement("keyframe"); frame; frame = frame->NextSiblingElement("keyframe")) {
    for (const auto* key = frame->FirstChildElement("key"); key; key = key->NextSiblingElement("key")) {
      const char* key_name = key->Attribute("name");
      names.push_back(key_name ? key_name : "(unnamed)");
      if (!chosen && (name.empty() || (key_name && name == key_name))) chosen = key;
    }
  }
  if (!chosen) {
    if (names.empty()) throw Error(path + ": has no <keyframe><key .../></keyframe>");
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(path + ": no key named '" + name + "'; its keys are: " + list);
  }
  const std::string where = path + ":" + std::to_string(chosen->GetLineNum()) + ": key";
  const int nq = model.mj->nq;
  Eigen::VectorXd qpos = Eigen::Map<const Eigen::VectorXd>(model.mj->qpos0, nq);
  // As in MJCF, a key without qpos means the model's qpos0.
  const char* text = chosen->Attribute("qpos");
  if (!text) return qpos;
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) throw Error(where + " qpos: '" + token + "' is not a number");
    values.push_back(value);
  }
  if (static_cast<int>(values.size()) != nq) {
    throw Error(where + " qpos has " + std::to_string(values.size()) + " values, model " + model.name + " has nq " +
                std::to_string(nq));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), nq);
}

Eigen::VectorXd poseFromFile(const Model& model, const std::string& path) {
  const std::string extension = lowerExtension(path);
  if (extension == ".npy" || extension == ".csv") {
    return readQposFile(path, model).qpos.row(0).transpose();
  }
  if (extension == ".xml") return keyFromFile(model, path, "");
  throw Error(path + ": unknown initial pose file type '" + extension +
              "'; expected .npy, .csv (as kinefit writes qpos.csv) or .xml (MuJoCo keyframes)");
}

std::string formatRange(double value, double lower, double upper, bool angle) {
  char text[200];
  if (angle) {
    const double deg = 180.0 / M_PI;
    std::snprintf(text, sizeof text, "%.4g rad (%.2f deg) is outside its range [%.4g, %.4g] rad ([%.2f, %.2f] deg)",
                  value, value * deg, lower, upper, lower * deg, upper * deg);
  } else {
    std::snprintf(text, sizeof text, "%.4g m is outside its range [%.4g, %.4g] m", value, lower, upper);
  }
  return text;
}

}  // namespace

Eigen::VectorXd checkedPose(const Model& model, const Eigen::VectorXd& qpos, const std::string& source) {
  const mjModel* m = model.mj.get();
  if (qpos.size() != m->nq) {
    throw Error(source + ": has " + std::to_string(qpos.size()) + " values, model " + model.name + " has nq " +
                std::to_string(m->nq));
  }
  const std::vector<std::string> names = model.qposNames();
  for (int i = 0; i < m->nq; ++i) {
    if (!std::isfinite(qpos[i])) throw Error(source + ": " + names[i] + " is not finite");
  }
  Eigen::VectorXd pose = qpos;
  Eigen::Map<Eigen::Vector4d> quaternion(pose.data() + model.root_qpos + 3);
  const double norm = quaternion.norm();
  if (!(norm > 1e-9)) throw Error(source + ": the root quaternion (" + names[model.root_qpos + 3] + "..) is zero");
  quaternion /= norm;
  // A value written with a few digits may sit a rounding error outside its limit.
  const double tolerance = 1e-9;
  for (const ScalarJoint& sj : model.scalar_joints) {
    const double value = pose[sj.qpos];
    if (value < sj.lower - tolerance || value > sj.upper + tolerance) {
      throw Error(source + ": joint " + model.jointName(sj.joint) + " at " +
                  formatRange(value, sj.lower, sj.upper, m->jnt_type[sj.joint] == mjJNT_HINGE));
    }
  }
  return pose;
}

Eigen::VectorXd readInitialPose(const Model& model, const std::string& spec) {
  const mjModel* m = model.mj.get();
  if (spec.empty()) throw Error("initial pose: empty; give a qpos file (.npy, .csv, .xml) or a keyframe name");
  const size_t hash = spec.rfind('#');
  if (hash != std::string::npos && hash > 0 && isFile(spec.substr(0, hash))) {
    const std::string path = spec.substr(0, hash);
    return checkedPose(model, keyFromFile(model, path, spec.substr(hash + 1)), spec);
  }
  if (isFile(spec)) return checkedPose(model, poseFromFile(model, spec), spec);
  const int key = mj_name2id(m, mjOBJ_KEY, spec.c_str());
  if (key >= 0) {
    const Eigen::VectorXd qpos = Eigen::Map<const Eigen::VectorXd>(m->key_qpos + static_cast<size_t>(key) * m->nq, m->nq);
    return checkedPose(model, qpos, "keyframe '" + spec + "' of " + model.mjcf_path);
  }
  throw Error("initial pose '" + spec + "': no such file, and model " + model.name +
              " has no keyframe of that name; its keyframes are: " + modelKeyframes(m));
}

}  // namespace kinefit::internal
