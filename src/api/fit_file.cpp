// kinefit::fitFile: a keypoint file fitted into a folder, whole or a chunk at a time
// (kinefit/fit_file.hpp). A chunked fit makes three passes over the sequence:
//  1. read every chunk once, so that a bad row fails before any fitting;
//  2. fit each chunk with fitSequence (its frames plus an overlap on either side, started from
//     the previous chunk's pose), keep the chunk's own frames in a scratch file and, per frame,
//     the fitted body's lowest foot point and the link angle: the floor needs every frame;
//  3. place the floor, then read the scratch file back a chunk at a time: shift, check (with one
//     frame of context on each side, so jitter and skating are as for the whole trajectory),
//     and stream qpos.csv, qpos.npy and frames.csv.
#include "kinefit/fit_file.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "api/fit_stages.hpp"
#include "api/reports.hpp"
#include "io/keypoint_input.hpp"
#include "io/keypoint_io.hpp"
#include "io/motion_export.hpp"
#include "io/qpos_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/interrupt.hpp"
#include "physics/fit_physics.hpp"
#include "physics/ground.hpp"
#include "physics/physics_checks.hpp"
#include "solve/link_loss.hpp"
#include "solve/sequence_fit.hpp"
#include "util/atomic_file.hpp"
#include "util/npy.hpp"
#include "util/progress.hpp"

namespace kinefit {
namespace fs = std::filesystem;
namespace {

using internal::FrameReport;

// The whole sequence is needed by the contact stage (each frame from the refined one before it),
// by smoothing, by a given jitter cap (one weight for the whole; the automatic one decides per
// chunk) and by the motion exports.
bool needsWholeSequence(const FileFitOptions& options) {
  const ExportOptions& e = options.exports;
  return options.fit.contacts || options.fit.smooth_window > 0 || options.fit.jitter_cap > 0 || e.mot ||
         e.poses || e.velocities;
}

void checkAgainstFrames(const FileFitOptions& options, int frames, const std::string& path) {
  if (options.fit.smooth_window > frames) {
    throw Error("fit: --smooth-window " + std::to_string(options.fit.smooth_window) + " is longer than the " +
                std::to_string(frames) + " frames fitted of " + path);
  }
  if (options.exports.keyframe >= frames) {
    throw Error("fit: --keyframe " + std::to_string(options.exports.keyframe) + " is outside the " +
                std::to_string(frames) + " frames fitted (0.." + std::to_string(frames - 1) + ") of " + path);
  }
}

void addSections(const nlohmann::json& sections, nlohmann::json* report) {
  if (!sections.is_object()) return;
  for (auto it = sections.begin(); it != sections.end(); ++it) (*report)[it.key()] = it.value();
}

FileFit fitWhole(const Model& model, const std::string& path, const std::string& dir, const FileFitOptions& options,
                 std::ostream* progress) {
  const KeypointInput input = readKeypoints(model, path, options.input);
  checkAgainstFrames(options, input.keypoints.frames, path);
  FitOptions fit_options = options.fit;
  fit_options.record["units_used"] = input.units;
  FileFit done(fit(model, input.keypoints, fit_options, progress));
  addSections(options.sections, &done.result.report);
  writeFitOutputs(dir, done.result, options.exports);
  done.frames = input.keypoints.frames;
  done.dropped_low_confidence = input.dropped_low_confidence;
  done.units = input.units;
  done.derived = input.keypoints.derived;
  return done;
}

// How a selection of frames [first, first + frames) of the file splits into chunks: chunk k's
// own frames are [begin(k), end(k)) of the selection, and it is fitted over its own frames and
// up to overlap more on either side.
struct Chunking {
  int first = 0, frames = 0, chunks = 1, size = 0, overlap = 0;
  int begin(int k) const { return std::min(frames, k * size); }
  int end(int k) const { return std::min(frames, (k + 1) * size); }
  int fitBegin(int k) const { return std::max(0, begin(k) - overlap); }
  int fitEnd(int k) const { return std::min(frames, end(k) + overlap); }
};

Chunking chunking(int first, int frames, const FileFitOptions& options) {
  Chunking c;
  c.first = first;
  c.frames = frames;
  c.chunks = (frames + options.chunk_frames - 1) / options.chunk_frames;
  c.size = (frames + c.chunks - 1) / c.chunks;  // equal chunks, none of a few frames at the end
  c.overlap = std::clamp(options.overlap_frames, 0, c.size / 4);
  return c;
}

// The per-frame results a fit reports, stored between the passes (one record per frame).
struct FrameRecord {
  double loss = 0, mean_angle = 0;
  int32_t links = 0, evaluations = 0, status = 0;  // status: index into the statuses seen
};

// A fitted chunk's own frames go to the scratch file of qpos rows and frame records.
class Scratch {
 public:
  Scratch(const std::string& dir, int nq)
      : nq_(nq),
        qpos_file_(internal::temporaryPathBeside((fs::path(dir) / "qpos_unplaced").string())),
        record_file_(internal::temporaryPathBeside((fs::path(dir) / "frame_records").string())),
        qpos_out_(qpos_file_.path(), dir + " (the fit's working file)"),
        record_out_(record_file_.path(), dir + " (the fit's working file)") {}

  void append(const QposTrajectory& qpos, const std::vector<FrameReport>& frames, int begin, int end) {
    qpos_out_.write(qpos.row(begin).data(), sizeof(double) * nq_ * static_cast<size_t>(end - begin));
    std::vector<FrameRecord> records;
    for (int f = begin; f < end; ++f) {
      const FrameReport& r = frames[f];
      const auto seen = std::find(statuses_.begin(), statuses_.end(), r.fit.status);
      const int status = static_cast<int>(seen - statuses_.begin());
      if (seen == statuses_.end()) statuses_.push_back(r.fit.status);
      records.push_back({r.fit.loss, r.fit.mean_angle, r.links, r.fit.evaluations, status});
    }
    record_out_.write(records.data(), sizeof(FrameRecord) * records.size());
  }
  void finish() {
    qpos_out_.close();
    record_out_.close();
  }

  // Rows [begin, end) of what was appended.
  QposTrajectory qpos(int begin, int end) const {
    QposTrajectory rows(end - begin, nq_);
    readAt(qpos_file_.path(), sizeof(double) * nq_ * static_cast<size_t>(begin), rows.data(),
           sizeof(double) * rows.size());
    return rows;
  }
  std::vector<FrameReport> frames(int begin, int end) const {
    std::vector<FrameRecord> records(end - begin);
    readAt(record_file_.path(), sizeof(FrameRecord) * static_cast<size_t>(begin), records.data(),
           sizeof(FrameRecord) * records.size());
    std::vector<FrameReport> frames(records.size());
    for (size_t i = 0; i < records.size(); ++i) {
      frames[i].fit.loss = records[i].loss;
      frames[i].fit.mean_angle = records[i].mean_angle;
      frames[i].fit.evaluations = records[i].evaluations;
      frames[i].fit.status = statuses_[records[i].status];
      frames[i].links = records[i].links;
    }
    return frames;
  }

 private:
  static void readAt(const std::string& path, size_t offset, void* data, size_t size) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(static_cast<char*>(data), static_cast<std::streamsize>(size));
    if (static_cast<size_t>(in.gcount()) != size) throw Error(path + ": cannot read back the fit's scratch file");
  }

  int nq_;
  internal::ScratchFile qpos_file_, record_file_;
  internal::FileWriter qpos_out_, record_out_;
  std::vector<std::string> statuses_;
};

// Removes the output folder if this fit made it and it is still empty (an error or a stop before
// the outputs were renamed into place).
class MadeFolder {
 public:
  explicit MadeFolder(const std::string& dir) : dir_(dir), existed_(fs::exists(dir)) {}
  ~MadeFolder() {
    std::error_code ec;
    if (!existed_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  }

 private:
  std::string dir_;
  bool existed_;
};

// The floor of the checks and placement from the per-frame lowest points (GroundPlacement as
// placeOnGround makes it for --ground auto, from statistics gathered chunk by chunk).
GroundPlacement placeAuto(const internal::Model& model, const internal::FitPhysics& physics,
                          const std::vector<double>& fitted_lowest, const std::vector<double>& keypoint_soles) {
  GroundPlacement placement;
  placement.mode = GroundSpec::Mode::Auto;
  placement.target = internal::modelFloorHeight(model);
  const bool no_foot_keypoints = internal::footKeypoints(model).empty();
  if (no_foot_keypoints || physics.checks.foot_geoms.empty()) {
    placement.reason = "not applied: " +
                       (no_foot_keypoints ? "layout '" + model.layout.name + "' maps no keypoint near the soles of " +
                                                model.name + " (ankle, heel or toe)"
                                          : model.name + " has no colliding foot geoms") +
                       "; give --ground HEIGHT or none";
    return placement;
  }
  internal::decideAutoGround(internal::groundFromSoles(fitted_lowest), internal::groundFromSoles(keypoint_soles),
                             &placement);
  return placement;
}

// True when some frame of keypoints has a link vector to fit.
bool anyFrameToFit(const internal::Model& model, const KeypointSequence& keypoints) {
  internal::FrameTargets targets;
  for (int f = 0; f < keypoints.frames; ++f) {
    internal::observedTargets(model, keypoints, f, &targets);
    if (!targets.empty()) return true;
  }
  return false;
}

// A chunk in which no frame can be fitted (the person out of view for minutes): every frame
// keeps the pose before it, as the empty frames of a fit do; fitSequence would refuse it.
internal::SequenceFit emptyChunk(const internal::Model& model, const KeypointSequence& keypoints,
                                 const Eigen::VectorXd& before, double scale) {
  internal::SequenceFit fit;
  const Eigen::VectorXd pose =
      before.size() ? before : Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(model.mj->qpos0, model.mj->nq));
  fit.qpos = pose.transpose().replicate(keypoints.frames, 1);
  fit.frames.resize(keypoints.frames);
  for (int f = 0; f < keypoints.frames; ++f) {
    fit.frames[f].fit.status = "empty";
    fit.empty_frames.push_back(f);
  }
  fit.scale = scale;
  return fit;
}

FileFit fitInChunks(const Model& given, const std::string& path, const std::string& dir,
                    const FileFitOptions& options, const internal::KeypointFile& file, const Chunking& c,
                    std::ostream* progress) {
  const internal::Model& given_model = given.impl();
  std::ostream silent(nullptr);
  std::ostream& log = progress ? *progress : silent;
  const bool quiet = progress == nullptr;
  checkAgainstFrames(options, c.frames, path);

  // Pass 1: every row read once, so that a bad one fails before the fitting; confidences counted
  // over each chunk's own frames.
  int dropped = 0;
  {
    internal::Progress reading("read", c.frames, quiet, log);
    for (int k = 0; k < c.chunks; ++k) {
      KeypointSequence raw = file.read(c.first + c.begin(k), c.first + c.end(k));
      if (options.input.min_confidence > 0) dropped += internal::dropLowConfidence(raw, options.input.min_confidence);
      reading.update(c.end(k));
    }
    reading.finish();
  }
  // Each chunk is prepared as readKeypoints prepares a file, with the units the first chunk
  // decides (a guess from its link lengths, unless the file or the options say).
  KeypointOptions chunk_input = options.input;
  chunk_input.frames = FrameRange();
  auto prepare = [&](int k) {
    return internal::prepareKeypoints(given_model, file.read(c.first + c.fitBegin(k), c.first + c.fitEnd(k)),
                                      chunk_input);
  };
  KeypointInput first = prepare(0);
  chunk_input.metres_per_unit = first.metres_per_unit;
  const double fps = first.keypoints.fps;
  const std::vector<std::string> derived = first.keypoints.derived;
  const std::string units = first.units;
  internal::checkFitOptions(given_model, first.keypoints, options.fit);

  FileFit done{FitResult(given)};
  FitResult& result = done.result;
  nlohmann::json scale_report;
  std::shared_ptr<const internal::Model> model = given.shared();
  if (auto scaled = internal::scaledModel(given_model, first.keypoints, options.fit.scale, &result.scaled_mjcf,
                                          &scale_report)) {
    model = scaled;
  }
  result.model = Model(model);
  const int nq = model->mj->nq;
  internal::SequenceFitOptions sequence = internal::sequenceOptions(*model, options.fit, true);
  // One root scale for every chunk (the first chunk's), so that the root does not jump at seams.
  sequence.scale = internal::estimateKeypointScale(*model, first.keypoints);
  const Eigen::VectorXd given_start = sequence.initial_qpos;

  const bool auto_ground = options.fit.ground.mode == GroundSpec::Mode::Auto;
  std::unique_ptr<internal::FitPhysics> physics;
  if (options.fit.checks || auto_ground) physics = std::make_unique<internal::FitPhysics>(model);
  const bool has_feet = auto_ground && !internal::footKeypoints(*model).empty() && !physics->checks.foot_geoms.empty();

  const MadeFolder made(dir);
  internal::OutputFiles files(dir);
  Scratch scratch(dir, nq);

  // Pass 2: the fits.
  internal::FitTotals totals;
  std::vector<double> fitted_lowest, keypoint_soles, link_angles;
  Eigen::VectorXd carried;  // the pose, from the chunk before, of the next chunk's first frame
  nlohmann::json chunk_caps = nlohmann::json::array();  // what the automatic jitter cap did per chunk
  internal::Progress fitting("fit", c.frames, quiet, log);
  for (int k = 0; k < c.chunks; ++k) {
    throwIfStopRequested();
    KeypointInput input = k == 0 ? std::move(first) : prepare(k);
    const KeypointSequence& keypoints = input.keypoints;
    // The paper's 1a starts every frame from the initial pose; every other mode continues from
    // the pose the chunk before fitted at this chunk's first frame.
    if (k > 0 && options.fit.algorithm != Algorithm::FromInitialPose) sequence.initial_qpos = carried;
    const internal::SequenceFit fit = anyFrameToFit(*model, keypoints)
                                          ? internal::fitSequence(*model, keypoints, sequence, silent)
                                          : emptyChunk(*model, keypoints, carried, sequence.scale);
    sequence.initial_qpos = given_start;
    const int offset = c.fitBegin(k);
    const int own_begin = c.begin(k) - offset, own_end = c.end(k) - offset;
    if (k + 1 < c.chunks) carried = fit.qpos.row(c.fitBegin(k + 1) - offset).transpose();

    totals.addFrames(fit, own_begin, own_end, offset);
    internal::JitterCapOutput cap_output;
    cap_output.wanted = fit.jitter_cap.target;
    nlohmann::json cap = internal::jitterCapJson(options.fit, fit, cap_output);
    if (!cap.is_null()) {
      cap["first_frame"] = offset;
      chunk_caps.push_back(std::move(cap));
    }
    totals.seconds += fit.seconds;
    totals.limb_restarts += fit.limb_restarts;
    // The automatic weights of the first chunk stand for all (each chunk has its own).
    if (k == 0) totals.takeWeights(fit);
    // As the scale: one root shift for every chunk, the first fitted chunk's.
    if (!sequence.root_shift.allFinite() && fit.empty_frames.size() < fit.frames.size()) {
      sequence.root_shift = totals.root_shift = fit.root_shift;
    }
    for (int f = own_begin; f < own_end; ++f) {
      link_angles.push_back(fit.frames[f].fit.status == "empty" ? internal::kNotMeasured : fit.frames[f].fit.mean_angle);
    }
    if (has_feet) {
      const QposTrajectory own = fit.qpos.middleRows(own_begin, own_end - own_begin);
      const std::vector<double> lowest = internal::lowestFootPoints(*physics, own);
      fitted_lowest.insert(fitted_lowest.end(), lowest.begin(), lowest.end());
      const std::vector<double> soles =
          internal::keypointSoles(*model, internal::fittedKeypoints(fit, keypoints), fit.scale);
      keypoint_soles.insert(keypoint_soles.end(), soles.begin() + own_begin, soles.begin() + own_end);
    }
    scratch.append(fit.qpos, fit.frames, own_begin, own_end);
    fitting.update(c.end(k));
  }
  fitting.finish();
  scratch.finish();
  if (static_cast<int>(totals.empty_frames.size()) == c.frames) {
    throw Error(path + ": no frame has enough keypoints to fit (every frame lacks the pairs of layout '" +
                model->layout.name + "' that make its link vectors)");
  }

  // The floor: from every frame's lowest foot point, or as placeOnGround places a given height.
  if (auto_ground) {
    result.ground = placeAuto(*model, *physics, fitted_lowest, keypoint_soles);
  } else {
    internal::SequenceFit unplaced;  // the shift is applied in pass 3
    unplaced.scale = sequence.scale;
    unplaced.qpos.resize(0, nq);
    result.ground = internal::placeOnGround(*model, physics.get(), KeypointSequence(), options.fit.ground, &unplaced);
  }
  std::vector<double>().swap(fitted_lowest);
  std::vector<double>().swap(keypoint_soles);

  // Pass 3: shift, check and write a chunk at a time.
  internal::FileWriter csv(files.add("qpos.csv"), (fs::path(dir) / "qpos.csv").string());
  internal::FileWriter npy(files.add("qpos.npy"), (fs::path(dir) / "qpos.npy").string());
  internal::FileWriter table(files.add("frames.csv"), (fs::path(dir) / "frames.csv").string());
  csv.write(internal::qposCsvHeader(*model));
  npy.write(internal::npyHeader({static_cast<size_t>(c.frames), static_cast<size_t>(nq)}));
  const internal::PhysicsModel* physics_model = options.fit.checks ? &physics->checks : nullptr;
  table.write(internal::frameTableHeader(physics_model, false));
  const CheckThresholds thresholds;
  std::unique_ptr<internal::CheckAccumulator> accumulator;
  if (physics_model) accumulator = std::make_unique<internal::CheckAccumulator>(*physics_model, thresholds, fps);
  double check_seconds = 0;
  internal::Progress writing("check and write", c.frames, quiet, log);
  for (int k = 0; k < c.chunks; ++k) {
    throwIfStopRequested();
    const int begin = c.begin(k), end = c.end(k);
    // One frame of context on either side: the checks of jitter and skating look at neighbours.
    const int from = std::max(0, begin - 1), to = std::min(c.frames, end + 1);
    QposTrajectory block = scratch.qpos(from, to);
    block.col(model->root_qpos + 2).array() += result.ground.shift;
    const QposTrajectory own = block.middleRows(begin - from, end - begin);
    const std::vector<FrameReport> frames = scratch.frames(begin, end);
    internal::CheckSeries series;
    if (physics_model) {
      const auto started = std::chrono::steady_clock::now();
      // With the keypoints around the chunk, as a whole fit's checks have them (jitter against theirs).
      const KeypointInput around =
          internal::prepareKeypoints(given_model, file.read(c.first + from, c.first + to), chunk_input);
      series = internal::checkTrajectory(*physics_model, *physics->ws, block, fps, &around.keypoints, sequence.scale);
      for (int f = begin; f < end; ++f) {
        internal::FrameChecks& checks = series.frames[f - from];
        checks.link_angle = link_angles[f];
        accumulator->add(checks, f);
      }
      check_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    }
    std::string rows;
    const size_t feet = physics_model ? physics_model->foot_geoms.size() : 0;
    for (int f = begin; f < end; ++f) {
      const internal::FrameChecks* checks = physics_model ? &series.frames[f - from] : nullptr;
      const char* contact = feet ? &series.foot_contact[static_cast<size_t>(f - from) * feet] : nullptr;
      internal::appendFrameRow(&rows, f, fps, frames[f - begin], physics_model, checks, contact, -1);
    }
    table.write(rows);
    csv.write(internal::qposCsvRows(own, begin, fps));
    npy.write(internal::npyData(own.data(), static_cast<size_t>(own.size())));
    if (options.exports.keyframe >= begin && options.exports.keyframe < end) {
      files.write("keyframe_" + std::to_string(options.exports.keyframe) + ".xml",
                  internal::keyframeXml(*model, own, options.exports.keyframe - begin));
    }
    writing.update(end);
  }
  writing.finish();
  csv.close();
  npy.close();
  table.close();

  // fit.json: the same fields as a whole fit's, from the totals and summaries gathered above.
  KeypointSequence described;  // what fitReport and optionsJson read of the keypoints
  described.source = path;
  described.fps = fps;
  described.first_frame = c.first;
  FitOptions recorded = options.fit;
  recorded.record["units_used"] = units;
  nlohmann::json sections = {{"ground", internal::groundJson(result.ground)}, {"contacts", nullptr}};
  if (accumulator) {
    result.checks = accumulator->summaries();
    result.check_floor = internal::describeCheckFloor(*physics_model);
    sections["physics"] = internal::physicsJson(*physics_model, thresholds, result.checks, fps, check_seconds);
  } else {
    sections["physics"] = nullptr;
  }
  sections["derived_keypoints"] = derived;
  sections["initial_qpos"] = internal::initialQposJson(sequence);
  sections["chunks"] = {{"chunks", c.chunks}, {"chunk_frames", c.size}, {"overlap_frames", c.overlap}};
  sections["jitter_cap"] = chunk_caps.empty() ? nlohmann::json(nullptr) : nlohmann::json{{"chunks", chunk_caps}};
  result.report = internal::fitReport(*model, described, totals,
                                      internal::optionsJson(described, recorded, sequence, scale_report), sections);
  addSections(options.sections, &result.report);
  if (!result.scaled_mjcf.empty()) {
    internal::nameScaledModel(given_model.mjcf_path, &result.report);
    files.write("model_scaled.xml", result.scaled_mjcf);
  }
  files.write("fit.json", result.report.dump(1) + "\n");
  files.commit();

  result.fps = fps;
  result.empty_frames = totals.empty_frames;
  result.spikes = totals.spikes;
  done.frames = c.frames;
  done.chunks = c.chunks;
  done.dropped_low_confidence = dropped;
  done.units = units;
  done.derived = derived;
  return done;
}

}  // namespace

FileFit fitFile(const Model& model, const std::string& path, const std::string& dir, const FileFitOptions& options,
                std::ostream* progress) {
  const internal::Model& m = model.impl();
  if (!model.hasLayout()) throw Error("fit: model " + model.path() + " was loaded without a layout");
  internal::KeypointReadOptions read = internal::keypointReadOptions(m.layout);
  read.format = options.input.format;
  read.fps = options.input.fps > 0 ? options.input.fps : 30;
  int first = 0, frames = 0;
  std::unique_ptr<internal::KeypointFile> file;
  if (options.chunk_frames > 0 && !needsWholeSequence(options)) {
    file = std::make_unique<internal::KeypointFile>(path, read);
    const auto [begin, end] = internal::frameBounds(options.input.frames, file->frames(), path);
    first = begin;
    frames = end - begin;
  }
  if (!file || frames <= options.chunk_frames) {
    file.reset();
    return fitWhole(model, path, dir, options, progress);
  }
  return fitInChunks(model, path, dir, options, *file, chunking(first, frames, options), progress);
}

}  // namespace kinefit
