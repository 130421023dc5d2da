// The files fit and validate write (kinefit/outputs.hpp).
#include "kinefit/outputs.hpp"

#include <cstdio>
#include <filesystem>
#include <vector>

#include "kinefit/error.hpp"
#include "io/motion_export.hpp"
#include "io/qpos_file.hpp"
#include "model/model.hpp"
#include "util/atomic_file.hpp"
#include "util/npy.hpp"

namespace kinefit {
namespace fs = std::filesystem;

std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps) {
  return internal::qposCsv(model.impl(), qpos, fps);
}

void writeQposNpy(const std::string& path, const QposTrajectory& qpos) {
  std::vector<double> data(qpos.data(), qpos.data() + qpos.size());
  internal::writeNpy(path, {static_cast<size_t>(qpos.rows()), static_cast<size_t>(qpos.cols())}, data);
}

void writeFitOutputs(const std::string& dir, const FitResult& result, const ExportOptions& exports) {
  if (exports.keyframe >= result.qpos.rows()) {
    throw Error("fit: --keyframe " + std::to_string(exports.keyframe) + " is outside the " +
                std::to_string(result.qpos.rows()) + " frames fitted (0.." + std::to_string(result.qpos.rows() - 1) +
                ")");
  }
  // Every file goes to a temporary name first and all are renamed at the end, fit.json last: a
  // full disk or a stop midway leaves the folder's earlier files as they were.
  internal::OutputFiles files(dir);
  files.write("qpos.csv", qposCsv(result.model, result.qpos, result.fps));
  files.write("qpos.npy", internal::npyBytes({static_cast<size_t>(result.qpos.rows()), static_cast<size_t>(result.qpos.cols())},
                                             std::vector<double>(result.qpos.data(), result.qpos.data() + result.qpos.size())));
  internal::addMotionExports(files, result.model.impl(), result.qpos, result.fps, exports);
  if (!result.scaled_mjcf.empty()) files.write("model_scaled.xml", result.scaled_mjcf);
  if (!result.frame_table.empty()) files.write("frames.csv", result.frame_table);
  files.write("fit.json", result.report.dump(1) + "\n");
  files.commit();
}

void writeTextFile(const std::string& path, const std::string& text) { internal::writeFileAtomically(path, text); }

void writeValidation(const std::string& path, const Validation& validation) {
  std::error_code ec;
  if (!fs::path(path).parent_path().empty()) fs::create_directories(fs::path(path).parent_path(), ec);
  internal::writeFileAtomically(path, validation.report.dump(1) + "\n");
}

}  // namespace kinefit
