// Which curve of a reference file is which joint of the model: `kinefit compare`'s --map, for
// another tool's coordinate names (OpenSim's knee_angle_r for the humanoid's knee_r_flexion).
#pragma once

#include <string>
#include <vector>

#include "model/model.hpp"

namespace kinefit::internal {

struct CoordinateMatch {
  std::string reference;  // the reference file's column label
  std::string joint;      // the model's hinge joint
  int qpos = -1;          // the joint's qpos address
  double sign = 1;        // the model's angle is sign x the reference's (+1 or -1)
};

// The qpos address of the model's hinge joint called name; throws with where (a message prefix)
// for a joint the model lacks or one that is not a hinge.
int hingeQpos(const Model& model, const std::string& name, const std::string& where);

// Reads a map: one "reference,joint[,sign]" per line (sign 1 or -1, default 1); blank lines and
// text after '#' are ignored. Throws kinefit::Error naming the file and line for a joint the
// model lacks or that is not a hinge, a sign other than +-1, a reference or joint named twice,
// or a line without two names; and for a map with no line.
std::vector<CoordinateMatch> readCoordinateMap(const std::string& path, const Model& model);

// Without a map: every hinge joint of the model whose name is one of labels, in MuJoCo's joint order.
std::vector<CoordinateMatch> matchJointsByName(const Model& model, const std::vector<std::string>& labels);

}  // namespace kinefit::internal
