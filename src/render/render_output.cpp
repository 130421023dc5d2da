#include "render/render_output.hpp"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>

#include "kinefit/error.hpp"
#include "kinefit/render.hpp"
#include "model/model.hpp"
#include "render/frame_draw.hpp"
#include "render/png_write.hpp"
#include "render/render_scene.hpp"
#include "render/video_pipe.hpp"
#include "util/atomic_file.hpp"
#include "util/progress.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

RenderKind renderKind(const std::string& out) {
  std::string extension = fs::path(out).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".mp4") return RenderKind::Video;
  if (extension == ".png") return RenderKind::Image;
  return RenderKind::Folder;
}

std::pair<int, int> frameSpan(const FrameRange& range, int frames) {
  long long begin = range.begin.value_or(0), end = range.end.value_or(frames);
  if (begin < 0) begin += frames;
  if (end < 0) end += frames;
  if (begin < 0 || begin >= frames || end < 0 || end > frames) {
    throw Error("render: --frames " + range.text + " is outside the " + std::to_string(frames) +
                " frames of the qpos (0-based, end excluded: 0:" + std::to_string(frames) + " is all of them)");
  }
  if (begin >= end) throw Error("render: --frames " + range.text + " selects no frame");
  return {static_cast<int>(begin), static_cast<int>(end)};
}

std::string frameFileName(int f) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", f);
  return name;
}

void checkRenderTarget(const std::string& out, RenderKind kind) {
  if (out.empty()) throw Error("render: --out is required (an .mp4, a .png or a folder)");
  const fs::path path(out);
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent)) throw Error("render: " + out + ": the folder " + parent.string() + " does not exist");
  if (access(parent.c_str(), W_OK) != 0) throw Error("render: " + out + ": the folder " + parent.string() + " is not writable");
  if (kind != RenderKind::Folder) {
    if (fs::is_directory(path)) throw Error("render: " + out + " is a folder; expected a file name");
    return;
  }
  if (!fs::exists(path)) return;
  if (!fs::is_directory(path)) throw Error("render: " + out + " is a file; a folder of frames needs a new or earlier render's folder");
  static const std::regex frame_name(R"(frame_\d{5,}\.png)");
  for (const fs::directory_entry& entry : fs::directory_iterator(path)) {
    if (!std::regex_match(entry.path().filename().string(), frame_name)) {
      throw Error("render: " + out + " holds " + entry.path().filename().string() +
                  ", not only frame_NNNNN.png files; not replacing it");
    }
  }
}

namespace {

// A path next to out that no other call uses, keeping out's extension (ffmpeg picks nothing by it,
// but a reader of a leftover sees what it was).
std::string temporaryNextTo(const std::string& out) {
  const fs::path path(out);
  const fs::path name = fs::path(uniqueTemporaryPath(path.filename().string() + ".tmp-", path.extension().string()));
  return (path.parent_path() / name.filename()).string();
}

// Removes a temporary file or folder when the render did not finish.
struct RemoveUnlessKept {
  std::string path;
  bool keep = false;
  ~RemoveUnlessKept() {
    std::error_code ignored;
    if (!keep) fs::remove_all(path, ignored);
  }
};

void renameInto(const std::string& from, const std::string& to, RenderKind kind) {
  std::error_code error;
  if (kind == RenderKind::Folder && fs::exists(to)) {
    // An earlier render's folder (checkRenderTarget): moved aside, replaced, then removed.
    const std::string old = temporaryNextTo(to);
    fs::rename(to, old, error);
    if (!error) fs::rename(from, to, error);
    if (error) {
      std::error_code ignored;
      if (!fs::exists(to)) fs::rename(old, to, ignored);
      throw Error("render: cannot rename " + from + " to " + to + ": " + error.message());
    }
    fs::remove_all(old, error);
    return;
  }
  fs::rename(from, to, error);
  if (error) throw Error("render: cannot rename " + from + " to " + to + ": " + error.message());
}

}  // namespace
}  // namespace kinefit::internal

namespace kinefit {

struct Renderer::Impl {
  std::shared_ptr<const internal::Model> model;
  internal::RenderScene scene;
  internal::RenderWorkspace ws;
  Impl(std::shared_ptr<const internal::Model> m, internal::RenderScene s)
      : model(std::move(m)), scene(std::move(s)), ws(scene) {}
};

Renderer::Renderer(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints,
                   const RenderOptions& options)
    : impl_(std::make_unique<Impl>(model.shared(), internal::makeRenderScene(model.shared(), qpos, keypoints, options))) {}

Renderer::~Renderer() = default;

int Renderer::frames() const { return static_cast<int>(impl_->scene.qpos.rows()); }

void Renderer::draw(int f, Image* image) {
  if (f < 0 || f >= frames()) {
    throw Error("render: frame " + std::to_string(f) + " is outside the " + std::to_string(frames()) + " frames");
  }
  internal::drawFrame(impl_->scene, impl_->ws, f, image);
}

Image Renderer::draw(int f) {
  Image image;
  draw(f, &image);
  return image;
}

std::string encodePng(const Image& image) { return internal::encodePngBytes(image); }

RenderSummary renderTrajectory(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints,
                               const RenderOptions& options, const RenderOutput& output, std::ostream* progress) {
  using namespace internal;
  namespace fs = std::filesystem;
  const RenderKind kind = renderKind(output.out);
  checkRenderTarget(output.out, kind);
  const int rows = static_cast<int>(qpos.rows());
  std::pair<int, int> span;
  if (kind == RenderKind::Image) {
    const int f = output.frame < 0 ? output.frame + rows : output.frame;
    if (f < 0 || f >= rows) {
      throw Error("render: --frame " + std::to_string(output.frame) + " is outside the " + std::to_string(rows) +
                  " frames of the qpos (0.." + std::to_string(rows - 1) + ")");
    }
    span = {f, f + 1};
  } else {
    span = frameSpan(output.frames, rows);
  }
  if (kind == RenderKind::Video) checkCanEncode(options.width, options.height);

  const auto started = std::chrono::steady_clock::now();
  Renderer renderer(model, qpos, keypoints, options);
  RenderSummary summary;
  summary.path = output.out;
  summary.frames = span.second - span.first;
  summary.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  RemoveUnlessKept temporary{temporaryNextTo(output.out)};
  std::unique_ptr<VideoPipe> video;
  if (kind == RenderKind::Video) video = std::make_unique<VideoPipe>(temporary.path, options.width, options.height, options.fps);
  if (kind == RenderKind::Folder && !fs::create_directory(temporary.path)) {
    throw Error("render: cannot create the folder " + temporary.path);
  }
  Progress bar("render", summary.frames, output.quiet || !progress, progress ? *progress : std::cerr);
  Image image;
  for (int f = span.first; f < span.second; ++f) {
    renderer.draw(f, &image);
    if (kind == RenderKind::Video) {
      video->write(image);
    } else {
      const std::string path = kind == RenderKind::Image ? temporary.path
                                                         : (fs::path(temporary.path) / frameFileName(f)).string();
      writeFileAtomically(path, encodePng(image));
    }
    bar.update(f - span.first + 1);
  }
  if (video) video->finish();
  renameInto(temporary.path, output.out, kind);
  temporary.keep = true;
  bar.finish();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() -
                    summary.setup_seconds;
  summary.frames_per_second = summary.seconds > 0 ? summary.frames / summary.seconds : 0;
  return summary;
}

}  // namespace kinefit
