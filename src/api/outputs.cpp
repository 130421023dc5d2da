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
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": cannot create the output folder");
  const fs::path base(dir);
  internal::writeFileAtomically((base / "qpos.csv").string(), qposCsv(result.model, result.qpos, result.fps));
  writeQposNpy((base / "qpos.npy").string(), result.qpos);
  internal::writeFileAtomically((base / "fit.json").string(), result.report.dump(1) + "\n");
  internal::writeMotionExports(dir, result.model.impl(), result.qpos, result.fps, exports);
  if (!result.scaled_mjcf.empty()) {
    internal::writeFileAtomically((base / "model_scaled.xml").string(), result.scaled_mjcf);
  }
}

void writeValidation(const std::string& path, const Validation& validation) {
  std::error_code ec;
  if (!fs::path(path).parent_path().empty()) fs::create_directories(fs::path(path).parent_path(), ec);
  internal::writeFileAtomically(path, validation.report.dump(1) + "\n");
}

}  // namespace kinefit
