// The fuzz targets: every reader of user input (keypoint files in each format, layout XML, qpos
// files, --init, --scale and --frames specs, compare's .mot references and maps) behind one
// signature. A harness returns normally for input it accepts and for input it refuses with kinefit::Error (one line, as for a user); any
// other exception, a crash, a hang or a sanitizer report is a finding. libFuzzer drives them
// (fuzz_target.cpp, built by tools/fuzz.sh) and test_corpus.cpp replays the seed corpus and every
// input a finding was made with (tests/fuzz/regressions/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace kinefit::fuzz {

using Harness = void (*)(const uint8_t* data, size_t size);

struct Target {
  std::string name;  // also the folder of its corpus and regressions: tests/fuzz/{corpus,regressions}/<name>/
  Harness run;
};

// keypoints_txt, keypoints_npy, keypoints_csv, keypoints_trc, layout_xml, qpos_csv, qpos_npy,
// init_spec, scale_spec, frames_spec, storage_mot, coordinate_map.
const std::vector<Target>& targets();

// The target called name, or null.
const Target* findTarget(const std::string& name);

// Loads what the targets share (the humanoid with h36m17) now rather than in the first input,
// whose time limit it would otherwise count against.
void prepareTargets();

}  // namespace kinefit::fuzz
