#include "harnesses.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "io/coordinate_map.hpp"
#include "io/initial_pose.hpp"
#include "io/keypoint_input.hpp"
#include "io/keypoint_io.hpp"
#include "io/qpos_file.hpp"
#include "io/storage_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/option_text.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "model/mujoco_errors.hpp"
#include "util/paths.hpp"

namespace kinefit::fuzz {
namespace {
namespace fs = std::filesystem;
using internal::Model;

// A folder of its own that is removed when the object is destroyed (at exit for a static).
struct ScratchFolder {
  std::string path;
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A folder of this process for the input files (memory-backed when /dev/shm exists), removed at
// exit by its own destructor: an exit handler registered while it is made would run after the
// path's destructor (fuzz.sh found that use after free in every target's exit).
const std::string& scratchDir() {
  static const ScratchFolder folder{[] {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path path = base / ("kinefit_fuzz_" + std::to_string(getpid()));
    fs::create_directories(path);
    return path.string();
  }()};
  return folder.path;
}

// Writes the input as a file named name in the scratch folder; returns its path.
std::string asFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// The humanoid with h36m17, loaded once: every target reads against it, as `kinefit fit` does.
const Model& humanoid() {
  static const std::shared_ptr<const Model> model =
      internal::loadModelAndLayout(internal::resolveDataPath("mjcf/humanoid.xml"), "h36m17");
  return *model;
}

std::string text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// Runs f, treating a kinefit::Error (bad input refused in one line) as the expected outcome.
template <typename F>
void refusingBadInput(F f) {
  try {
    f();
  } catch (const Error&) {
  }
}

void readKeypointFile(const char* name, KeypointFormat format, const uint8_t* data, size_t size) {
  const Model& model = humanoid();
  const std::string path = asFile(name, data, size);
  refusingBadInput([&] {
    KeypointOptions options;
    options.format = format;
    // Prepared as a fit takes them: virtual keypoints, the up axis and the unit guess run too.
    internal::loadKeypoints(model, path, options);
  });
}

void keypointsTxt(const uint8_t* data, size_t size) { readKeypointFile("input.txt", KeypointFormat::Text, data, size); }
void keypointsNpy(const uint8_t* data, size_t size) { readKeypointFile("input.npy", KeypointFormat::Npy, data, size); }
void keypointsCsv(const uint8_t* data, size_t size) { readKeypointFile("input.csv", KeypointFormat::Csv, data, size); }
void keypointsTrc(const uint8_t* data, size_t size) { readKeypointFile("input.trc", KeypointFormat::Trc, data, size); }

void layoutXml(const uint8_t* data, size_t size) {
  const Model& model = humanoid();
  const std::string path = asFile("layout.xml", data, size);
  // Read, then resolved onto the humanoid as Model::load does (sites, mappings, links).
  refusingBadInput([&] { internal::modelWithLayout(model.mj, model.mjcf_path, internal::readLayout(path)); });
}

void qposCsv(const uint8_t* data, size_t size) {
  const std::string path = asFile("qpos.csv", data, size);
  refusingBadInput([&] { internal::readQposFile(path, humanoid()); });
}

void qposNpy(const uint8_t* data, size_t size) {
  const std::string path = asFile("qpos.npy", data, size);
  refusingBadInput([&] { internal::readQposFile(path, humanoid()); });
}

// The first byte picks what the rest is: the spec text itself (0), or a file the spec names: a
// keyframe XML (1; "file.xml#frame_0" when the byte is 4), a qpos .csv (2) or a qpos .npy (3).
void initSpec(const uint8_t* data, size_t size) {
  if (size == 0) return;
  const Model& model = humanoid();
  const int mode = data[0] % 5;
  std::string spec;
  if (mode == 0) {
    spec = text(data + 1, size - 1);
    // A spec naming a device or a huge system file would make the harness read it, not test kinefit.
    if (spec.rfind("/dev/", 0) == 0 || spec.rfind("/proc/", 0) == 0 || spec.rfind("/sys/", 0) == 0) return;
  } else {
    static const char* names[] = {"", "key.xml", "init.csv", "init.npy", "key.xml"};
    spec = asFile(names[mode], data + 1, size - 1) + (mode == 4 ? "#frame_0" : "");
  }
  refusingBadInput([&] { internal::readInitialPose(model, spec); });
}

void scaleSpec(const uint8_t* data, size_t size) {
  refusingBadInput([&] { parseScale(text(data, size)); });
}

// Parsed, then applied to a sequence of 10 frames as a fit applies it.
void framesSpec(const uint8_t* data, size_t size) {
  refusingBadInput([&] {
    const FrameRange range = parseFrameRange(text(data, size));
    KeypointSequence sequence;
    sequence.frames = 10;
    sequence.keypoints = 2;
    sequence.source = "ten_frames";
    sequence.xyz.assign(10 * 2 * 3, 0.5);
    internal::selectFrames(sequence, range);
    if (sequence.frames < 1 || sequence.xyz.size() != static_cast<size_t>(sequence.frames) * 6) std::abort();
  });
}

// An OpenSim storage file (.mot, .sto), as `kinefit compare --reference` reads one.
void storageMot(const uint8_t* data, size_t size) {
  refusingBadInput([&] { internal::parseStorageText(text(data, size), "fuzz.mot"); });
}

// A `kinefit compare --map` file against the humanoid.
void coordinateMap(const uint8_t* data, size_t size) {
  const std::string path = asFile("map.csv", data, size);
  refusingBadInput([&] { internal::readCoordinateMap(path, humanoid()); });
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"keypoints_txt", keypointsTxt}, {"keypoints_npy", keypointsNpy}, {"keypoints_csv", keypointsCsv},
      {"keypoints_trc", keypointsTrc}, {"layout_xml", layoutXml},       {"qpos_csv", qposCsv},
      {"qpos_npy", qposNpy},           {"init_spec", initSpec},         {"scale_spec", scaleSpec},
      {"frames_spec", framesSpec},     {"storage_mot", storageMot},     {"coordinate_map", coordinateMap},
  };
  return all;
}

void prepareTargets() {
  humanoid();
  scratchDir();
}

const Target* findTarget(const std::string& name) {
  for (const Target& target : targets()) {
    if (target.name == name) return &target;
  }
  return nullptr;
}

}  // namespace kinefit::fuzz
