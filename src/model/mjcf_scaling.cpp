#include "model/mjcf_scaling.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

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



}  // namespace

std::string formatScaleFactor(double factor) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", factor);
  return text;
}

void checkScaleFactor(double factor, const std::string& what) {
  if (!std::isfinite(factor) || factor <= 0) {
    throw Error(what + ": a scale factor must be a positive number, got " + formatScaleFactor(factor));
  }
}

std::map<std::string, double> uniformBodyScale(const Model& model, double factor) {
  checkScaleFactor(factor, "uniform scale");
  std::map<std::string, double> scale;
  for (int b = 1; b < model.mj->nbody; ++b) {
    const std::string name = model.bodyName(b);
    if (!name.empty()) scale[name] = factor;
  }
  return scale;
}

std::string scaleMjcf(const std::string& mjcf_path, const std::map<std::string, double>& body_scale) {
  for (const auto& [body, factor] : body_scale) checkScaleFactor(factor, mjcf_path + ": body '" + body + "'");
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

}  // namespace kinefit::internal
