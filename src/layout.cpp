#include "layout.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>

#include "error.hpp"

namespace kinefit {
namespace fs = std::filesystem;

int Layout::keypointIndex(const std::string& name) const {
  auto it = std::find(keypoints.begin(), keypoints.end(), name);
  return it == keypoints.end() ? -1 : static_cast<int>(it - keypoints.begin());
}

namespace {

std::string where(const std::string& path, const tinyxml2::XMLElement* element) {
  return path + ":" + std::to_string(element->GetLineNum());
}

std::string requiredAttribute(const std::string& path, const tinyxml2::XMLElement* element,
                              const char* name) {
  const char* value = element->Attribute(name);
  if (!value || !*value) {
    throw Error(where(path, element) + ": <" + element->Name() + "> needs a '" + name +
                "' attribute");
  }
  return value;
}

int keypointByName(const Layout& layout, const tinyxml2::XMLElement* element, const char* attribute) {
  const std::string name = requiredAttribute(layout.path, element, attribute);
  const int index = layout.keypointIndex(name);
  if (index < 0) {
    std::string known;
    for (const auto& k : layout.keypoints) known += (known.empty() ? "" : ", ") + k;
    throw Error(where(layout.path, element) + ": unknown keypoint '" + name +
                "'; the layout's keypoints are: " + known);
  }
  return index;
}

LayoutLink readLink(const Layout& layout, const LayoutMapping& mapping,
                    const tinyxml2::XMLElement* element) {
  LayoutLink link;
  link.line = element->GetLineNum();
  link.keypoint_from = keypointByName(layout, element, "from");
  link.keypoint_to = keypointByName(layout, element, "to");
  if (link.keypoint_from == link.keypoint_to) {
    throw Error(where(layout.path, element) + ": a link needs two different keypoints");
  }
  const char* site_from = element->Attribute("site_from");
  const char* site_to = element->Attribute("site_to");
  link.site_from = site_from ? site_from : mapping.keypoint_site[link.keypoint_from];
  link.site_to = site_to ? site_to : mapping.keypoint_site[link.keypoint_to];
  if (link.site_from.empty() || link.site_to.empty()) {
    throw Error(where(layout.path, element) + ": link " + layout.keypoints[link.keypoint_from] +
                " -> " + layout.keypoints[link.keypoint_to] +
                " uses a keypoint with no <site> in mapping '" + mapping.model +
                "' (map it, or give site_from/site_to)");
  }
  return link;
}

LayoutMapping readMapping(const Layout& layout, const tinyxml2::XMLElement* element) {
  LayoutMapping mapping;
  mapping.model = requiredAttribute(layout.path, element, "model");
  mapping.root_keypoint = requiredAttribute(layout.path, element, "root");
  keypointByName(layout, element, "root");
  mapping.keypoint_site.assign(layout.keypoints.size(), "");
  // Sites first, so links can refer to them wherever they appear in the file.
  for (auto* site = element->FirstChildElement("site"); site; site = site->NextSiblingElement("site")) {
    const int index = keypointByName(layout, site, "keypoint");
    if (!mapping.keypoint_site[index].empty()) {
      throw Error(where(layout.path, site) + ": keypoint '" + layout.keypoints[index] +
                  "' is mapped twice in mapping '" + mapping.model + "'");
    }
    mapping.keypoint_site[index] = requiredAttribute(layout.path, site, "site");
  }
  if (mapping.keypoint_site[layout.keypointIndex(mapping.root_keypoint)].empty()) {
    throw Error(where(layout.path, element) + ": the root keypoint '" + mapping.root_keypoint +
                "' has no <site> in mapping '" + mapping.model + "'");
  }
  for (auto* child = element->FirstChildElement(); child; child = child->NextSiblingElement()) {
    const std::string tag = child->Name();
    if (tag == "local") {
      mapping.local_links.push_back(readLink(layout, mapping, child));
    } else if (tag == "global") {
      mapping.global_links.push_back(readLink(layout, mapping, child));
    } else if (tag != "site") {
      throw Error(where(layout.path, child) + ": unexpected <" + tag +
                  "> in <mapping>; expected <site>, <local> or <global>");
    }
  }
  if (mapping.local_links.empty() && mapping.global_links.empty()) {
    throw Error(where(layout.path, element) + ": mapping '" + mapping.model + "' has no links");
  }
  return mapping;
}

}  // namespace

Layout readLayout(const std::string& path) {
  tinyxml2::XMLDocument document;
  if (document.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    const int line = document.ErrorLineNum();
    throw Error(path + (line > 0 ? ":" + std::to_string(line) : "") + ": cannot read layout: " +
                document.ErrorStr());
  }
  const tinyxml2::XMLElement* root = document.RootElement();
  if (!root || std::string(root->Name()) != "layout") {
    throw Error(path + ": the root element must be <layout>");
  }
  Layout layout;
  layout.path = path;
  layout.name = requiredAttribute(path, root, "name");
  for (auto* k = root->FirstChildElement("keypoint"); k; k = k->NextSiblingElement("keypoint")) {
    const std::string name = requiredAttribute(path, k, "name");
    if (layout.keypointIndex(name) >= 0) {
      throw Error(where(path, k) + ": keypoint '" + name + "' is declared twice");
    }
    layout.keypoints.push_back(name);
  }
  if (layout.keypoints.empty()) throw Error(path + ": the layout declares no <keypoint>");
  for (auto* m = root->FirstChildElement("mapping"); m; m = m->NextSiblingElement("mapping")) {
    layout.mappings.push_back(readMapping(layout, m));
  }
  if (layout.mappings.empty()) throw Error(path + ": the layout has no <mapping> onto any model");
  return layout;
}

Layout findLayout(const std::string& name_or_path, const std::string& models_dir) {
  std::error_code ec;
  if (name_or_path.find('/') != std::string::npos ||
      (name_or_path.size() > 4 && name_or_path.substr(name_or_path.size() - 4) == ".xml")) {
    if (!fs::is_regular_file(name_or_path, ec)) {
      throw Error(name_or_path + ": layout file not found");
    }
    return readLayout(name_or_path);
  }
  const fs::path shipped = fs::path(models_dir) / (name_or_path + ".xml");
  if (fs::is_regular_file(shipped, ec)) return readLayout(shipped.string());
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(models_dir, ec)) {
    if (entry.path().extension() == ".xml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown layout '" + name_or_path + "'; shipped layouts in " + models_dir + ": " +
              (known.empty() ? "(none)" : known) + " (or give the path of a layout XML)");
}

}  // namespace kinefit
