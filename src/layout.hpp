// Keypoint layouts (which keypoints an estimator emits, in which order) and their mapping onto
// the sites of an MJCF model, read from models/<name>.xml with tinyxml2.
//
// Schema (see README "Layout files"):
//   <layout name="h36m17">
//     <keypoint name="pelvis"/> ...                      order = index in the input
//     <mapping model="kinefit_humanoid" root="pelvis">   model = the MJCF <mujoco model=...>
//       <site keypoint="pelvis" site="pelvis"/> ...       keypoint -> model site
//       <local from="pelvis" to="hip_r"/> ...             link vectors of the local term
//       <global from="pelvis" to="thorax" site_to="neck"/> root-to-limb vectors; site_from /
//     </mapping>                                          site_to override the keypoint's site
//   </layout>
#pragma once

#include <string>
#include <vector>

namespace kinefit {

// One link vector: from keypoint a to keypoint b, compared with the model's vector from site
// site_from to site_to (world frame).
struct LayoutLink {
  int keypoint_from = 0;
  int keypoint_to = 0;
  std::string site_from;
  std::string site_to;
  int line = 0;  // line in the layout file, for messages
};

struct LayoutMapping {
  std::string model;                      // MJCF model name this mapping is written for
  std::string root_keypoint;              // keypoint whose position drives the root translation
  std::vector<std::string> keypoint_site; // per keypoint; empty string = not mapped
  std::vector<LayoutLink> local_links;
  std::vector<LayoutLink> global_links;
};

struct Layout {
  std::string name;
  std::string path;  // file it was read from
  std::vector<std::string> keypoints;
  std::vector<LayoutMapping> mappings;

  // Index of the keypoint called name, or -1.
  int keypointIndex(const std::string& name) const;
};

// Reads a layout file; throws kinefit::Error naming the file and line for malformed content
// (unknown keypoint names in a mapping, duplicates, missing attributes).
Layout readLayout(const std::string& path);

// Resolves "h36m17" (a shipped layout name) or a path to an XML file. Shipped layouts are looked
// for in models_dir; an unknown name is an error listing the shipped ones.
Layout findLayout(const std::string& name_or_path, const std::string& models_dir);

}  // namespace kinefit
