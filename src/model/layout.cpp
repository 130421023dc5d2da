#include "model/layout.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "kinefit/error.hpp"
#include "util/text.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

int Layout::keypointIndex(const std::string& name) const {
  auto it = std::find(keypoints.begin(), keypoints.end(), name);
  return it == keypoints.end() ? -1 : static_cast<int>(it - keypoints.begin());
}

std::vector<std::string> Layout::inputNames() const {
  return std::vector<std::string>(keypoints.begin(), keypoints.begin() + input_keypoints);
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

std::vector<std::string> splitWords(const char* text) {
  std::vector<std::string> words;
  std::istringstream in(text ? text : "");
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

// Aliases are matched case-insensitively against file headers, so a name or alias that differs
// from another keypoint's only by case would make a file ambiguous.
void readInputKeypoint(Layout& layout, const tinyxml2::XMLElement* element,
                       std::map<std::string, int>* file_names) {
  const std::string& path = layout.path;
  const std::string name = requiredAttribute(path, element, "name");
  if (layout.keypointIndex(name) >= 0) {
    throw Error(where(path, element) + ": keypoint '" + name + "' is declared twice");
  }
  const int index = static_cast<int>(layout.keypoints.size());
  std::vector<std::string> aliases;
  std::vector<std::string> names = {name};
  for (const std::string& alias : splitWords(element->Attribute("alias"))) names.push_back(alias);
  for (size_t i = 0; i < names.size(); ++i) {
    const auto [it, inserted] = file_names->emplace(lowercase(names[i]), index);
    if (!inserted && it->second != index) {
      throw Error(where(path, element) + ": " + (i == 0 ? "name" : "alias") + " '" + names[i] + "' of keypoint '" +
                  name + "' is also a name or alias of keypoint '" + layout.keypoints[it->second] +
                  "' (names and aliases are matched case-insensitively)");
    }
    if (i > 0 && inserted) aliases.push_back(names[i]);
  }
  bool optional = false;
  if (element->QueryBoolAttribute("optional", &optional) == tinyxml2::XML_WRONG_ATTRIBUTE_TYPE) {
    throw Error(where(path, element) + ": optional=\"" + element->Attribute("optional") +
                "\" of keypoint '" + name + "'; expected true or false");
  }
  layout.keypoints.push_back(name);
  layout.aliases.push_back(aliases);
  layout.optional.push_back(optional);
}

// fallback="a b" of each <keypoint>, once every input keypoint is known: distinct input
// keypoints other than itself, without a fallback of their own (no chains to resolve).
void readFallbacks(Layout& layout, const tinyxml2::XMLElement* root) {
  layout.fallback.assign(layout.input_keypoints, {});
  int k = 0;
  for (auto* e = root->FirstChildElement("keypoint"); e; e = e->NextSiblingElement("keypoint"), ++k) {
    for (const std::string& source : splitWords(e->Attribute("fallback"))) {
      const int index = layout.keypointIndex(source);
      if (index < 0 || index == k) {
        throw Error(where(layout.path, e) + ": fallback '" + source + "' of keypoint '" + layout.keypoints[k] +
                    "' must name another <keypoint> of the layout");
      }
      if (std::find(layout.fallback[k].begin(), layout.fallback[k].end(), index) != layout.fallback[k].end()) {
        throw Error(where(layout.path, e) + ": fallback of keypoint '" + layout.keypoints[k] + "' lists '" + source +
                    "' twice");
      }
      layout.fallback[k].push_back(index);
    }
  }
  for (int i = 0; i < layout.input_keypoints; ++i) {
    for (int source : layout.fallback[i]) {
      if (!layout.fallback[source].empty()) {
        throw Error(layout.path + ": fallback of keypoint '" + layout.keypoints[i] + "' uses '" +
                    layout.keypoints[source] + "', which has a fallback itself");
      }
    }
  }
}

VirtualKeypoint readVirtualKeypoint(Layout& layout, const tinyxml2::XMLElement* element) {
  const std::string& path = layout.path;
  const std::string name = requiredAttribute(path, element, "name");
  if (layout.keypointIndex(name) >= 0) {
    throw Error(where(path, element) + ": keypoint '" + name + "' is declared twice");
  }
  VirtualKeypoint result;
  result.line = element->GetLineNum();
  result.keypoint = static_cast<int>(layout.keypoints.size());
  const std::vector<std::string> sources = splitWords(requiredAttribute(path, element, "mean").c_str());
  if (sources.empty()) {
    throw Error(where(path, element) + ": virtual keypoint '" + name + "' needs keypoint names in 'mean'");
  }
  for (const std::string& source : sources) {
    const int index = layout.keypointIndex(source);
    if (index < 0) {
      std::string known;
      for (const auto& k : layout.keypoints) known += (known.empty() ? "" : ", ") + k;
      throw Error(where(path, element) + ": virtual keypoint '" + name + "' is the mean of unknown keypoint '" +
                  source + "'; it can use the keypoints declared before it: " + known);
    }
    if (std::find(result.sources.begin(), result.sources.end(), index) != result.sources.end()) {
      throw Error(where(path, element) + ": virtual keypoint '" + name + "' lists '" + source +
                  "' twice (use weights to count it more)");
    }
    result.sources.push_back(index);
  }
  const char* weights = element->Attribute("weights");
  if (!weights) {
    result.weights.assign(sources.size(), 1.0 / static_cast<double>(sources.size()));
  } else {
    const std::vector<std::string> words = splitWords(weights);
    if (words.size() != sources.size()) {
      throw Error(where(path, element) + ": virtual keypoint '" + name + "' has " + std::to_string(words.size()) +
                  " weights for " + std::to_string(sources.size()) + " keypoints in 'mean'");
    }
    double sum = 0;
    for (const std::string& word : words) {
      char* end = nullptr;
      const double w = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0' || !std::isfinite(w)) {
        throw Error(where(path, element) + ": weight '" + word + "' of virtual keypoint '" + name +
                    "' is not a finite number");
      }
      result.weights.push_back(w);
      sum += w;
    }
    // A sum near zero would scale the point towards infinity rather than average it.
    if (!(std::abs(sum) > 1e-9)) {
      throw Error(where(path, element) + ": the weights of virtual keypoint '" + name +
                  "' sum to zero; they are divided by their sum");
    }
    for (double& w : result.weights) w /= sum;
  }
  layout.keypoints.push_back(name);
  return result;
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
  for (auto* child = root->FirstChildElement(); child; child = child->NextSiblingElement()) {
    const std::string tag = child->Name();
    if (tag != "keypoint" && tag != "virtual" && tag != "mapping") {
      throw Error(where(path, child) + ": unexpected <" + tag +
                  "> in <layout>; expected <keypoint>, <virtual> or <mapping>");
    }
  }
  std::map<std::string, int> file_names;
  for (auto* k = root->FirstChildElement("keypoint"); k; k = k->NextSiblingElement("keypoint")) {
    readInputKeypoint(layout, k, &file_names);
  }
  if (layout.keypoints.empty()) throw Error(path + ": the layout declares no <keypoint>");
  layout.input_keypoints = static_cast<int>(layout.keypoints.size());
  readFallbacks(layout, root);
  for (auto* v = root->FirstChildElement("virtual"); v; v = v->NextSiblingElement("virtual")) {
    layout.virtual_keypoints.push_back(readVirtualKeypoint(layout, v));
  }
  for (auto* m = root->FirstChildElement("mapping"); m; m = m->NextSiblingElement("mapping")) {
    layout.mappings.push_back(readMapping(layout, m));
  }
  if (layout.mappings.empty()) throw Error(path + ": the layout has no <mapping> onto any model");
  return layout;
}

std::vector<std::string> shippedLayoutNames(const std::string& models_dir) {
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(models_dir, ec)) {
    if (entry.path().extension() == ".xml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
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
  std::string known;
  for (const auto& n : shippedLayoutNames(models_dir)) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown layout '" + name_or_path + "'; shipped layouts in " + models_dir + ": " +
              (known.empty() ? "(none)" : known) + " (or give the path of a layout XML)");
}

}  // namespace kinefit::internal
