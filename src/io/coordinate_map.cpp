#include "io/coordinate_map.hpp"

#include <fstream>
#include <map>

#include "kinefit/error.hpp"
#include "util/text.hpp"

namespace kinefit::internal {

int hingeQpos(const Model& model, const std::string& name, const std::string& where) {
  const mjModel* m = model.mj.get();
  const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
  if (id < 0) throw Error(where + "model " + model.name + " has no joint '" + printableCell(name) + "'");
  if (m->jnt_type[id] != mjJNT_HINGE) {
    throw Error(where + "joint '" + name + "' of model " + model.name + " is not a hinge; compare takes hinge joints");
  }
  return m->jnt_qposadr[id];
}

std::vector<CoordinateMatch> readCoordinateMap(const std::string& path, const Model& model) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open for reading (no such file, or permissions?)");
  std::vector<CoordinateMatch> matches;
  std::map<std::string, int> references, joints;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path + ":" + std::to_string(number) + ": ";
    const std::string content = trim(line.substr(0, line.find('#')));
    if (content.empty()) continue;
    const std::vector<std::string> cells = splitCells(content, ',');
    if (cells.size() < 2 || cells.size() > 3 || cells[0].empty() || cells[1].empty()) {
      throw Error(where + "expected 'reference,joint' or 'reference,joint,sign', got '" + printableCell(content) + "'");
    }
    CoordinateMatch match;
    match.reference = cells[0];
    match.joint = cells[1];
    match.qpos = hingeQpos(model, match.joint, where);
    if (cells.size() == 3) {
      if (!parseNumber(cells[2], &match.sign) || (match.sign != 1 && match.sign != -1)) {
        throw Error(where + "sign '" + printableCell(cells[2]) + "'; expected 1 or -1");
      }
    }
    if (const auto [it, inserted] = references.emplace(match.reference, number); !inserted) {
      throw Error(where + "'" + match.reference + "' is mapped already (line " + std::to_string(it->second) + ")");
    }
    if (const auto [it, inserted] = joints.emplace(match.joint, number); !inserted) {
      throw Error(where + "joint '" + match.joint + "' is mapped already (line " + std::to_string(it->second) + ")");
    }
    matches.push_back(match);
  }
  if (in.bad()) throw Error(path + ": read error");
  if (matches.empty()) throw Error(path + ": no 'reference,joint[,sign]' line");
  return matches;
}

std::vector<CoordinateMatch> matchJointsByName(const Model& model, const std::vector<std::string>& labels) {
  const mjModel* m = model.mj.get();
  std::vector<CoordinateMatch> matches;
  for (int j = 0; j < m->njnt; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (m->jnt_type[j] != mjJNT_HINGE || !name) continue;
    for (const std::string& label : labels) {
      if (label != name) continue;
      matches.push_back({name, name, m->jnt_qposadr[j], 1});
      break;
    }
  }
  return matches;
}

}  // namespace kinefit::internal
