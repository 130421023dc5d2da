#include "model_scaling.hpp"

#include <tinyxml2.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

#include <unistd.h>

#include "atomic_file.hpp"
#include "error.hpp"

namespace kinefit {
namespace fs = std::filesystem;
namespace {

using RowMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

double median(std::vector<double> values) {
  const size_t n = values.size();
  std::sort(values.begin(), values.end());
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string formatFactor(double factor) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", factor);
  return text;
}

void checkFactor(double factor, const std::string& what) {
  if (!std::isfinite(factor) || factor <= 0) {
    throw Error(what + ": a scale factor must be a positive number, got " + formatFactor(factor));
  }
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
                  " length is " + formatFactor(segment.factor) + " times the model's (allowed " +
                  formatFactor(options.min_factor) + " to " + formatFactor(options.max_factor) +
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
    segment.implausible = relative > options.max_relative_factor || relative < 1 / options.max_relative_factor;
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
      throw Error(keypoints.source + ": the scale of body '" + name + "' came out as " + formatFactor(factor[b]) +
                  " (allowed " + formatFactor(options.min_factor) + " to " + formatFactor(options.max_factor) +
                  "); the keypoints' segment lengths disagree too much with each other");
    }
    if (!name.empty()) estimate.body_scale[name] = factor[b];
  }
  return estimate;
}

// ---------------------------------------------------------------------------------------------
// MJCF editing

std::vector<double> parseNumbers(const std::string& file, const tinyxml2::XMLElement* e, const char* attribute) {
  std::vector<double> values;
  const char* text = e->Attribute(attribute);
  const char* cursor = text;
  while (true) {
    while (*cursor && std::isspace(static_cast<unsigned char>(*cursor))) ++cursor;
    if (!*cursor) break;
    char* end = nullptr;
    const double v = std::strtod(cursor, &end);
    if (end == cursor) {
      throw Error(file + ": line " + std::to_string(e->GetLineNum()) + ": <" + e->Name() + " " + attribute + "=\"" +
                  text + "\"> is not a list of numbers");
    }
    values.push_back(v);
    cursor = end;
  }
  return values;
}

void scaleAttribute(const std::string& file, tinyxml2::XMLElement* e, const char* attribute, double factor) {
  if (!e->Attribute(attribute) || factor == 1.0) return;
  std::string text;
  char number[40];
  for (double v : parseNumbers(file, e, attribute)) {
    std::snprintf(number, sizeof number, "%.12g", v * factor);
    text += (text.empty() ? "" : " ") + std::string(number);
  }
  e->SetAttribute(attribute, text.c_str());
}

bool named(const tinyxml2::XMLElement* e, const char* name) { return std::strcmp(e->Name(), name) == 0; }

class MjcfScaler {
 public:
  MjcfScaler(const std::string& path, const std::map<std::string, double>& scale)
      : path_(path), dir_(fs::absolute(fs::path(path)).parent_path()), scale_(scale) {}

  std::string run() {
    if (document_.LoadFile(path_.c_str()) != tinyxml2::XML_SUCCESS) {
      throw Error(path_ + ": cannot read the MJCF file: " + std::string(document_.ErrorStr()));
    }
    tinyxml2::XMLElement* root = document_.RootElement();
    if (!root || !named(root, "mujoco")) throw Error(path_ + ": the root element is not <mujoco>");
    int budget = 100;
    inlineIncludes(root, &budget);
    absoluteAssetPaths(root);
    collectDefaults(root);
    for (tinyxml2::XMLElement* world = root->FirstChildElement("worldbody"); world;
         world = world->NextSiblingElement("worldbody")) {
      for (tinyxml2::XMLElement* body = world->FirstChildElement("body"); body; body = body->NextSiblingElement("body")) {
        scaleBody(body, 1.0, "main", true);
      }
    }
    std::string unknown;
    for (const auto& [name, factor] : scale_) {
      if (!seen_.count(name)) unknown += (unknown.empty() ? "" : ", ") + name;
    }
    if (!unknown.empty()) {
      std::string bodies;
      for (const std::string& name : body_names_) bodies += (bodies.empty() ? "" : ", ") + name;
      throw Error(path_ + ": cannot scale bodies that the model lacks: " + unknown + "; its bodies are: " + bodies);
    }
    std::string source = fs::absolute(fs::path(path_)).string();
    for (size_t i = source.find("--"); i != std::string::npos; i = source.find("--")) source.replace(i, 2, "-");
    document_.InsertFirstChild(document_.NewComment(
        (" Scaled by kinefit " KINEFIT_VERSION " from " + source + "; includes resolved, asset paths absolute. ").c_str()));
    tinyxml2::XMLPrinter printer;
    document_.Print(&printer);
    return printer.CStr();
  }

 private:
  // MuJoCo 2.2.2 pastes the children of an included file's <mujoco> in place of <include>, with
  // paths relative to the main file's folder; doing the same makes the result one file.
  void inlineIncludes(tinyxml2::XMLElement* parent, int* budget) {
    tinyxml2::XMLElement* e = parent->FirstChildElement();
    while (e) {
      if (!named(e, "include")) {
        inlineIncludes(e, budget);
        e = e->NextSiblingElement();
        continue;
      }
      if (--*budget < 0) throw Error(path_ + ": more than 100 <include>s; is an include circular?");
      const char* file = e->Attribute("file");
      if (!file) throw Error(path_ + ": line " + std::to_string(e->GetLineNum()) + ": <include> without file=");
      fs::path included(file);
      if (included.is_relative()) included = dir_ / included;
      tinyxml2::XMLDocument other;
      if (other.LoadFile(included.string().c_str()) != tinyxml2::XML_SUCCESS) {
        throw Error(path_ + ": cannot read the included file " + included.string() + ": " + other.ErrorStr());
      }
      const tinyxml2::XMLElement* other_root = other.RootElement();
      if (!other_root || !named(other_root, "mujoco")) {
        throw Error(included.string() + ": the included file's root element is not <mujoco>");
      }
      tinyxml2::XMLNode* after = e;
      for (const tinyxml2::XMLNode* node = other_root->FirstChild(); node; node = node->NextSibling()) {
        after = parent->InsertAfterChild(after, node->DeepClone(&document_));
      }
      tinyxml2::XMLElement* next = e->NextSiblingElement();  // the first pasted element, if any
      parent->DeleteChild(e);
      e = next;
    }
  }

  void absoluteAssetPaths(tinyxml2::XMLElement* root) {
    std::string meshdir, texturedir;
    bool strippath = false;
    for (tinyxml2::XMLElement* c = root->FirstChildElement("compiler"); c; c = c->NextSiblingElement("compiler")) {
      if (const char* v = c->Attribute("assetdir")) meshdir = texturedir = v;
      if (const char* v = c->Attribute("meshdir")) meshdir = v;
      if (const char* v = c->Attribute("texturedir")) texturedir = v;
      if (c->Attribute("strippath")) strippath = c->BoolAttribute("strippath");
    }
    const char* file_attributes[] = {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"};
    std::vector<tinyxml2::XMLElement*> stack = {root};
    while (!stack.empty()) {
      tinyxml2::XMLElement* e = stack.back();
      stack.pop_back();
      for (tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) stack.push_back(c);
      const bool texture = named(e, "texture");
      if (!texture && !named(e, "mesh") && !named(e, "skin") && !named(e, "hfield")) continue;
      for (const char* attribute : file_attributes) {
        const char* value = e->Attribute(attribute);
        if (!value || !*value) continue;
        fs::path file(value);
        if (strippath) file = file.filename();
        if (file.is_relative()) {
          const fs::path folder(texture ? texturedir : meshdir);
          file = (folder.is_absolute() ? folder : dir_ / folder) / file;
        }
        e->SetAttribute(attribute, file.lexically_normal().string().c_str());
      }
    }
    if (strippath) {
      for (tinyxml2::XMLElement* c = root->FirstChildElement("compiler"); c; c = c->NextSiblingElement("compiler")) {
        if (c->Attribute("strippath")) c->SetAttribute("strippath", "false");
      }
    }
  }

  void collectDefaults(tinyxml2::XMLElement* root) {
    std::vector<tinyxml2::XMLElement*> stack;
    for (tinyxml2::XMLElement* d = root->FirstChildElement("default"); d; d = d->NextSiblingElement("default")) {
      classes_["main"].push_back(d);
      stack.push_back(d);
    }
    while (!stack.empty()) {
      tinyxml2::XMLElement* d = stack.back();
      stack.pop_back();
      for (tinyxml2::XMLElement* c = d->FirstChildElement("default"); c; c = c->NextSiblingElement("default")) {
        if (const char* name = c->Attribute("class")) classes_[name].push_back(c);
        stack.push_back(c);
      }
    }
  }

  // The value a default class gives attribute of tag, following the class's parents.
  const char* defaultValue(const std::string& cls, const char* tag, const char* attribute) const {
    const auto it = classes_.find(cls);
    if (it == classes_.end()) return nullptr;
    for (const tinyxml2::XMLElement* d : it->second) {
      for (const tinyxml2::XMLElement* cur = d; cur && named(cur, "default"); cur = cur->Parent()->ToElement()) {
        const tinyxml2::XMLElement* t = cur->FirstChildElement(tag);
        if (t && t->Attribute(attribute)) return t->Attribute(attribute);
      }
    }
    return nullptr;
  }

  // Copies attributes that defaults set onto the element, so that scaling it sees them.
  void materialise(tinyxml2::XMLElement* e, const std::string& cls, std::initializer_list<const char*> attributes) {
    for (const char* attribute : attributes) {
      if (e->Attribute(attribute)) continue;
      if (const char* value = defaultValue(cls, e->Name(), attribute)) e->SetAttribute(attribute, value);
    }
  }

  std::string describe(const tinyxml2::XMLElement* e, const std::string& body) const {
    const char* name = e->Attribute("name");
    return path_ + ": line " + std::to_string(e->GetLineNum()) + ": <" + e->Name() + (name ? " name=\"" + std::string(name) + "\"" : "") +
           "> in body '" + body + "'";
  }

  void scaleBody(tinyxml2::XMLElement* body, double parent_scale, const std::string& inherited_class, bool top) {
    const char* name_attribute = body->Attribute("name");
    const std::string name = name_attribute ? name_attribute : "";
    double s = parent_scale;
    if (!name.empty()) {
      body_names_.push_back(name);
      const auto it = scale_.find(name);
      if (it != scale_.end()) {
        s = it->second;
        seen_.insert(name);
      }
    }
    const std::string cls = body->Attribute("childclass") ? body->Attribute("childclass") : inherited_class;
    scaleAttribute(path_, body, "pos", top ? s : parent_scale);
    for (tinyxml2::XMLElement* c = body->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (named(c, "body")) {
        scaleBody(c, s, cls, false);
        continue;
      }
      if (s == 1.0) continue;
      const std::string element_class = c->Attribute("class") ? c->Attribute("class") : cls;
      if (named(c, "geom")) {
        materialise(c, element_class, {"type", "mesh", "size", "fromto", "pos", "mass"});
        const char* type = c->Attribute("type");
        if ((type && std::strcmp(type, "mesh") == 0) || c->Attribute("mesh")) {
          throw Error(describe(c, name) + " is a mesh, which kinefit cannot scale (mesh assets are shared); scale "
                      "the mesh file or replace the geom by primitives");
        }
        for (const char* attribute : {"size", "fromto", "pos"}) scaleAttribute(path_, c, attribute, s);
        scaleAttribute(path_, c, "mass", s * s * s);
      } else if (named(c, "site")) {
        materialise(c, element_class, {"pos", "fromto"});
        scaleAttribute(path_, c, "pos", s);
        scaleAttribute(path_, c, "fromto", s);
      } else if (named(c, "joint")) {
        materialise(c, element_class, {"pos"});
        scaleAttribute(path_, c, "pos", s);
      } else if (named(c, "inertial")) {
        scaleAttribute(path_, c, "pos", s);
        scaleAttribute(path_, c, "mass", s * s * s);
        scaleAttribute(path_, c, "diaginertia", std::pow(s, 5));
        scaleAttribute(path_, c, "fullinertia", std::pow(s, 5));
      } else if (named(c, "camera") || named(c, "light")) {
        scaleAttribute(path_, c, "pos", s);
      } else if (named(c, "composite")) {
        throw Error(describe(c, name) + " is a composite, which kinefit cannot scale");
      }
    }
  }

  std::string path_;
  fs::path dir_;
  const std::map<std::string, double>& scale_;
  tinyxml2::XMLDocument document_;
  std::map<std::string, std::vector<const tinyxml2::XMLElement*>> classes_;
  std::set<std::string> seen_;
  std::vector<std::string> body_names_;
};

double parseFactor(const std::string& text, const std::string& context) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw Error("--scale: '" + text + "' is not a number (expected auto, none, FACTOR or BODY=FACTOR,...)" + context);
  }
  checkFactor(value, "--scale" + context);
  return value;
}

std::string trim(const std::string& text) {
  const size_t a = text.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return text.substr(a, text.find_last_not_of(" \t") - a + 1);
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

// The model's MJCF scaled by body_scale, loaded with the same layout (through a temporary file:
// MuJoCo 2.2.2 loads MJCF from files or a VFS only).
std::shared_ptr<const Model> loadScaledModel(const Model& model, const std::map<std::string, double>& body_scale) {
  const fs::path path = uniqueTemporaryPath("kinefit_scaled_", ".xml");
  writeFileAtomically(path.string(), scaleMjcf(model.mjcf_path, body_scale));
  std::shared_ptr<const Model> scaled;
  try {
    scaled = loadModel(path.string(), model.layout);
  } catch (...) {
    std::remove(path.string().c_str());
    throw;
  }
  std::remove(path.string().c_str());
  return scaled;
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

ScaleSpec parseScaleSpec(const std::string& text_in) {
  const std::string text = trim(text_in);
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  ScaleSpec spec;
  if (lower == "none") return spec;
  if (lower == "auto") {
    spec.mode = ScaleSpec::Mode::Auto;
    return spec;
  }
  if (text.find('=') == std::string::npos) {
    spec.mode = ScaleSpec::Mode::Uniform;
    spec.factor = parseFactor(text, "");
    return spec;
  }
  spec.mode = ScaleSpec::Mode::PerBody;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t eq = item.find('=');
    const std::string body = trim(item.substr(0, eq));
    if (eq == std::string::npos || body.empty()) {
      throw Error("--scale: '" + trim(item) + "' is not BODY=FACTOR");
    }
    if (spec.bodies.count(body)) throw Error("--scale: body '" + body + "' is given twice");
    spec.bodies[body] = parseFactor(trim(item.substr(eq + 1)), " for body '" + body + "'");
  }
  return spec;
}

std::map<std::string, double> uniformBodyScale(const Model& model, double factor) {
  checkFactor(factor, "uniform scale");
  std::map<std::string, double> scale;
  for (int b = 1; b < model.mj->nbody; ++b) {
    const std::string name = model.bodyName(b);
    if (!name.empty()) scale[name] = factor;
  }
  return scale;
}

std::string scaleMjcf(const std::string& mjcf_path, const std::map<std::string, double>& body_scale) {
  for (const auto& [body, factor] : body_scale) checkFactor(factor, mjcf_path + ": body '" + body + "'");
  return MjcfScaler(mjcf_path, body_scale).run();
}

void writeScaledMjcf(const std::string& mjcf_path, const std::map<std::string, double>& body_scale,
                     const std::string& out_path) {
  writeFileAtomically(out_path, scaleMjcf(mjcf_path, body_scale));
  try {
    loadMjcf(out_path);
  } catch (const Error& e) {
    std::remove(out_path.c_str());
    throw Error(out_path + ": the scaled copy of " + mjcf_path + " does not load: " + e.what());
  }
}

}  // namespace kinefit
