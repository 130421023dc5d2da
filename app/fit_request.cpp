#include "fit_request.hpp"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "kinefit/error.hpp"
#include "kinefit/kinefit.hpp"

namespace kinefit::cli {
namespace fs = std::filesystem;

std::string fileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the keypoint file");
  uint64_t hash = 14695981039346656037ull;
  std::vector<char> block(1 << 20);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      hash ^= static_cast<unsigned char>(block[i]);
      hash *= 1099511628211ull;
    }
  }
  if (in.bad()) throw Error(path + ": read error");
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, hash);
  return text;
}

nlohmann::json fitRequest(const FitCommand& c) {
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(c.keypoints, ec);
  if (ec) throw Error(c.keypoints + ": cannot read the keypoint file: " + ec.message());
  const nlohmann::json flags = {
      {"model", c.model},
      {"layout", c.layout},
      {"format", c.format},
      {"up", c.up},
      {"units", c.units},
      {"fps", c.fps},
      {"min_confidence", c.min_confidence},
      {"frames", c.frames},
      {"algorithm", c.algorithm},
      {"lambda", c.lambda},
      {"init", c.init},
      {"scale", c.scale},
      {"smooth_window", c.smooth_window},
      {"smooth_order", c.smooth_order},
      {"jitter_cap", c.jitter_cap},
      {"exports", c.exports},
      {"keyframe", c.keyframe},
      {"ground", c.ground},
      {"checks", c.checks},
      {"contacts", c.contacts},
      {"contact_terms", c.contact_terms},
      {"contact_sweeps", c.contact_sweeps},
      {"neutral_weight", c.neutral_weight},
      {"max_evaluations", c.max_evaluations},
      {"keep_spikes", c.keep_spikes},
      {"chunk_frames", c.chunk_frames},
  };
  return {{"input", {{"path", c.keypoints}, {"bytes", bytes}, {"fnv1a64", fileHash(c.keypoints)}}},
          {"flags", flags},
          {"kinefit_version", version()}};
}

std::string incompleteReason(const std::string& dir, const nlohmann::json& request) {
  const fs::path base(dir);
  std::ifstream in(base / "fit.json");
  if (!in) return "no fit.json";
  nlohmann::json recorded;
  try {
    in >> recorded;
  } catch (const nlohmann::json::exception&) {
    return "fit.json is not valid JSON";
  }
  if (!recorded.is_object() || !recorded.contains("request")) return "fit.json records no request (an older kinefit)";
  const nlohmann::json& was = recorded["request"];
  // The input by content: the same file under another path (relative, say) is the same input.
  const nlohmann::json input = was.value("input", nlohmann::json::object());
  if (input.value("bytes", nlohmann::json()) != request["input"]["bytes"] ||
      input.value("fnv1a64", nlohmann::json()) != request["input"]["fnv1a64"]) {
    return "fit.json was made from other input bytes";
  }
  if (was.value("kinefit_version", "") != request["kinefit_version"]) return "fit.json was made by another kinefit version";
  const nlohmann::json flags = was.value("flags", nlohmann::json::object());
  for (auto it = request["flags"].begin(); it != request["flags"].end(); ++it) {
    if (!flags.contains(it.key()) || flags[it.key()] != it.value()) {
      std::string flag = it.key() == "checks" ? "no-checks" : it.key();
      for (char& ch : flag) ch = ch == '_' ? '-' : ch;
      return "fit.json was made with other options (--" + flag + ")";
    }
  }
  for (const char* name : {"qpos.csv", "qpos.npy"}) {
    if (!fs::is_regular_file(base / name)) return std::string("no ") + name;
  }
  return "";
}

}  // namespace kinefit::cli
