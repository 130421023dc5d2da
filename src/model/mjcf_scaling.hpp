// A scaled copy of an MJCF file, written with tinyxml2 (MuJoCo 2.2.2 cannot save an edited model).
//
// Scale convention: a body's factor s_b scales everything expressed in that body's frame: its
// child bodies' pos, its geoms (pos, fromto, every size component: isotropic, so radii and
// half-lengths alike), sites (pos, fromto; not size, they are markers), joints (pos), inertial
// pos, cameras and lights (pos). Masses scale by s_b^3 and inertias by s_b^5 (constant density);
// geoms without explicit mass get theirs from MuJoCo's density as usual. A body directly in the
// worldbody also has its own pos scaled by s_b, so a uniform factor scales the whole model about
// the world origin and a model standing on z = 0 still does.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "model/model.hpp"

namespace kinefit::internal {

// Every named body of the model scaled by factor (> 0, else kinefit::Error).
std::map<std::string, double> uniformBodyScale(const Model& model, double factor);

// The MJCF text of mjcf_path with each body scaled by body_scale (body name -> factor > 0; a
// body not listed takes its parent's factor, the world's is 1, so {root: 0.9} scales all).
// <include>s are resolved inline (paths relative to mjcf_path's folder, as MuJoCo does) and
// asset file= paths made absolute, so the text loads from any folder. Geometric attributes that
// <default> classes set (geom size/fromto/pos/mass, site pos/fromto, joint pos) are written onto
// the elements of scaled bodies before scaling. Everything else is kept. Throws kinefit::Error
// for unknown body names, factors <= 0, unreadable files, and mesh geoms or composites in a
// scaled body (a mesh asset is shared; scale the mesh file instead).
std::string scaleMjcf(const std::string& mjcf_path, const std::map<std::string, double>& body_scale);

// Writes scaleMjcf's text to out_path atomically and checks that MuJoCo loads it (removing it
// and throwing kinefit::Error with MuJoCo's message if not).
void writeScaledMjcf(const std::string& mjcf_path, const std::map<std::string, double>& body_scale,
                     const std::string& out_path);

// The model's MJCF scaled by body_scale, loaded with the same layout (through a temporary file:
// MuJoCo 2.2.2 loads MJCF from files or a VFS only).
std::shared_ptr<const Model> loadScaledModel(const Model& model, const std::map<std::string, double>& body_scale);

// Throws kinefit::Error "<what>: a scale factor must be a positive number, got X" unless factor > 0.
void checkScaleFactor(double factor, const std::string& what);

// A factor as messages print it (%g).
std::string formatScaleFactor(double factor);

}  // namespace kinefit::internal
