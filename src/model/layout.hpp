// Keypoint layouts (which keypoints an estimator emits, in which order) and their mapping onto
// the sites of an MJCF model, read from models/<name>.xml with tinyxml2.
//
// Schema (see README "Layout files"):
//   <layout name="coco17">
//     <keypoint name="hip_l"/> ...                       order = index in the input
//     <keypoint name="hip_r" alias="right_hip RHip"/>    alias: other names (space-separated)
//                                                        accepted, case-insensitively, for this
//                                                        keypoint in CSV headers and TRC markers
//     <keypoint name="ear_l" optional="true"/>           a CSV or TRC file may lack it altogether;
//                                                        it is then missing in every frame
//     <keypoint name="pelvis" fallback="hip_l hip_r"/>   a CSV or TRC file may lack it too: it is
//                                                        then the mean of those (input) keypoints
//     <virtual name="pelvis" mean="hip_l hip_r"/>        computed, not read: the mean of earlier
//     <virtual name="x" mean="a b" weights="2 1"/>       keypoints, or sum(w_i p_i) / sum(w_i)
//     <mapping model="kinefit_humanoid" root="pelvis">   model = the MJCF <mujoco model=...>
//       <site keypoint="pelvis" site="pelvis"/> ...       keypoint -> model site
//       <local from="pelvis" to="hip_r"/> ...             link vectors of the local term
//       <global from="pelvis" to="thorax" site_to="neck"/> root-to-limb vectors; site_from /
//     </mapping>                                          site_to override the keypoint's site
//   </layout>
// Virtual keypoints come after every <keypoint> in Layout::keypoints (in the order they are
// declared, wherever they appear in the file), so mappings, links and keypointIndex treat them
// like any other keypoint; files hold only the first input_keypoints. Weights are normalised by
// their sum, which keeps a virtual keypoint an affine combination: it moves with its sources
// under any rotation, translation or change of units.
#pragma once

#include <string>
#include <vector>

namespace kinefit::internal {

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

// A keypoint computed from others: position sum(weights[i] * p(sources[i])), weights summing
// to 1; missing when any source is missing.
struct VirtualKeypoint {
  int keypoint = 0;            // index in Layout::keypoints, >= Layout::input_keypoints
  std::vector<int> sources;    // indices of input keypoints or earlier virtual ones
  std::vector<double> weights; // one per source, normalised to sum 1
  int line = 0;                // line in the layout file, for messages
};

struct Layout {
  std::string name;
  std::string path;  // file it was read from
  // Input keypoints (file order) first, then the virtual ones.
  std::vector<std::string> keypoints;
  int input_keypoints = 0;                        // how many keypoints a file holds per frame
  std::vector<std::vector<std::string>> aliases;  // per input keypoint: other accepted names
  std::vector<bool> optional;                     // per input keypoint: files may lack it
  // Per input keypoint: the input keypoints whose mean stands in for it when a named file (CSV,
  // TRC) lacks it (<keypoint fallback="hip_l hip_r">); empty when it has none.
  std::vector<std::vector<int>> fallback;
  std::vector<VirtualKeypoint> virtual_keypoints; // in keypoint order
  std::vector<LayoutMapping> mappings;

  // Index of the keypoint called name, or -1.
  int keypointIndex(const std::string& name) const;

  // The names of the keypoints a file holds, in file order (the first input_keypoints).
  std::vector<std::string> inputNames() const;
};

// Reads a layout file; throws kinefit::Error naming the file and line for malformed content
// (unknown keypoint names in a mapping or a virtual keypoint, duplicates, clashing aliases,
// missing attributes, bad weights).
Layout readLayout(const std::string& path);

// The names of the shipped layouts in models_dir (its .xml files), sorted.
std::vector<std::string> shippedLayoutNames(const std::string& models_dir);

// Resolves "h36m17" (a shipped layout name) or a path to an XML file. Shipped layouts are looked
// for in models_dir; an unknown name is an error listing the shipped ones.
Layout findLayout(const std::string& name_or_path, const std::string& models_dir);

}  // namespace kinefit::internal
