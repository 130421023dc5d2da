// An MP4 video written by ffmpeg (Debian's ffmpeg, H.264 with libx264) from raw RGB frames fed
// through a pipe: kinefit renders while ffmpeg encodes in its own process, on the other core.
#pragma once

#include <sys/types.h>

#include <string>

#include "kinefit/render.hpp"

namespace kinefit::internal {

// The absolute path of program found on PATH, or "" when it is not there.
std::string findOnPath(const std::string& program);

// ffmpeg's arguments after the program name: raw rgb24 width x height frames at fps from stdin,
// H.264 (yuv420p, which browsers play; faststart, so that a page can start it at once) into path.
std::vector<std::string> ffmpegArguments(int width, int height, double fps, const std::string& path);

// Throws kinefit::Error unless an .mp4 of width x height can be made: even sizes (H.264 in
// yuv420p) and ffmpeg on PATH; returns ffmpeg's path.
std::string checkCanEncode(int width, int height);

class VideoPipe {
 public:
  // Starts ffmpeg (found on PATH) writing path. Throws kinefit::Error when ffmpeg is not on PATH
  // or cannot be started, or when width or height is odd (H.264 in yuv420p needs even sizes).
  VideoPipe(const std::string& path, int width, int height, double fps);
  // Kills and reaps an ffmpeg that was not finished (after an error elsewhere).
  ~VideoPipe();
  VideoPipe(const VideoPipe&) = delete;
  VideoPipe& operator=(const VideoPipe&) = delete;

  // Sends one frame (width x height, rows top to bottom). Throws kinefit::Error with ffmpeg's
  // message when it has stopped reading.
  void write(const Image& frame);
  // Closes the pipe and waits for ffmpeg; throws kinefit::Error with its message when it failed.
  void finish();

 private:
  [[noreturn]] void fail(const std::string& what);
  std::string path_;
  int width_, height_;
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  std::string log_path_;  // ffmpeg's stderr, read back for messages
};

}  // namespace kinefit::internal
