// Option values as typed on a command line, parsed for the edges (kinefit/option_text.hpp).
#include "kinefit/option_text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "kinefit/error.hpp"
#include "util/text.hpp"

namespace kinefit {
using internal::lowercase;
using internal::quoted;
using internal::trim;

namespace {

// An optional sign and digits, nothing else; false for anything else or a value beyond int.
bool parseFrameIndex(const std::string& text, long long* value) {
  const size_t digits = text.find_first_not_of("+-") == 1 ? 1 : 0;
  if (text.size() <= digits || text.size() - digits > 10 ||
      text.find_first_not_of("0123456789", digits) != std::string::npos)
    return false;
  *value = std::stoll(text.substr(digits)) * (text[0] == '-' ? -1 : 1);
  return true;
}

void checkScaleFactor(double factor, const std::string& what) {
  if (!std::isfinite(factor) || factor <= 0) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", factor);
    throw Error(what + ": a scale factor must be a positive number, got " + text);
  }
}

double parseScaleFactor(const std::string& text, const std::string& context) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw Error("--scale: '" + text + "' is not a number (expected auto, none, FACTOR or BODY=FACTOR,...)" + context);
  }
  checkScaleFactor(value, "--scale" + context);
  return value;
}

}  // namespace

void parseAlgorithm(const std::string& text, FitOptions* options) {
  if (text == "frame") {
    options->algorithm = Algorithm::FastFrames;
    return;
  }
  if (text == "sequence") {
    options->algorithm = Algorithm::FastSequence;
    return;
  }
  if (text == "1a") {
    options->algorithm = Algorithm::FromInitialPose;
    return;
  }
  if (text == "1b") {
    options->algorithm = Algorithm::FromPreviousFrame;
    return;
  }
  if (text.size() > 2 && text.compare(0, 2, "2_") == 0 &&
      text.find_first_not_of("0123456789", 2) == std::string::npos && text.size() < 8) {
    const int m = std::stoi(text.substr(2));
    if (m >= 2) {
      options->algorithm = Algorithm::Patches;
      options->patch_frames = m;
      return;
    }
  }
  throw Error("unknown algorithm '" + text +
              "'; expected sequence, frame, 1a, 1b or 2_M with a patch of M >= 2 frames (2_3, 2_5)");
}

KeypointFormat parseKeypointFormat(const std::string& text) {
  if (text == "auto") return KeypointFormat::Auto;
  if (text == "txt" || text == "text") return KeypointFormat::Text;
  if (text == "npy") return KeypointFormat::Npy;
  if (text == "csv") return KeypointFormat::Csv;
  if (text == "trc") return KeypointFormat::Trc;
  throw Error("unknown keypoint format '" + text + "'; expected auto, txt, npy, csv or trc");
}

UpAxis parseUpAxis(const std::string& text) {
  std::string name = lowercase(trim(text));
  UpAxis up;
  if (!name.empty() && (name[0] == '+' || name[0] == '-')) {
    up.sign = name[0] == '-' ? -1 : 1;
    name.erase(0, 1);
  }
  if (name.size() != 1 || name[0] < 'x' || name[0] > 'z')
    throw Error("up axis " + quoted(text) +
                " is not supported; expected x, y or z with an optional sign (+z, -y, ...)");
  up.axis = name[0] - 'x';
  return up;
}

double parseUnits(const std::string& text) {
  const std::string lower = lowercase(trim(text));
  if (lower == "m") return 1.0;
  if (lower == "cm") return 0.01;
  if (lower == "mm") return 0.001;
  if (lower == "auto") return 0.0;
  throw Error("units " + quoted(text) + " are not supported; expected m, cm, mm or auto");
}

FrameRange parseFrameRange(const std::string& spec) {
  FrameRange range;
  const std::string text = trim(spec);
  if (text.empty()) return range;
  range.text = text;
  const size_t colon = text.find(':');
  long long begin = 0, end = 0;
  const std::string first = colon == std::string::npos ? text : trim(text.substr(0, colon));
  const std::string second = colon == std::string::npos ? "" : trim(text.substr(colon + 1));
  const bool well_formed = colon != std::string::npos && text.find(':', colon + 1) == std::string::npos &&
                           (first.empty() || parseFrameIndex(first, &begin)) &&
                           (second.empty() || parseFrameIndex(second, &end));
  if (!well_formed)
    throw Error("frames " + quoted(spec) +
                " is not a frame range; expected A:B (0-based, B excluded), A: to the end, :B from the start, "
                "negative numbers counting from the end");
  if (!first.empty()) range.begin = begin;
  if (!second.empty()) range.end = end;
  return range;
}

ScaleSpec parseScale(const std::string& text_in) {
  const std::string text = trim(text_in);
  const std::string lower = lowercase(text);
  ScaleSpec spec;
  if (lower == "none") return spec;
  if (lower == "auto") {
    spec.mode = ScaleSpec::Mode::Auto;
    return spec;
  }
  if (text.find('=') == std::string::npos) {
    spec.mode = ScaleSpec::Mode::Uniform;
    spec.factor = parseScaleFactor(text, "");
    return spec;
  }
  spec.mode = ScaleSpec::Mode::PerBody;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t eq = item.find('=');
    const std::string body = trim(item.substr(0, eq));
    if (eq == std::string::npos || body.empty()) throw Error("--scale: '" + trim(item) + "' is not BODY=FACTOR");
    if (spec.bodies.count(body)) throw Error("--scale: body '" + body + "' is given twice");
    spec.bodies[body] = parseScaleFactor(trim(item.substr(eq + 1)), " for body '" + body + "'");
  }
  return spec;
}

GroundSpec parseGround(const std::string& text) {
  GroundSpec spec;
  if (text == "auto") return spec;
  if (text == "none") {
    spec.mode = GroundSpec::Mode::None;
    return spec;
  }
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
    throw Error("--ground '" + text + "': expected auto, none or a height in metres (e.g. 0 or -0.02)");
  }
  spec.mode = GroundSpec::Mode::Height;
  spec.height = value;
  return spec;
}

double parseJitterCap(const std::string& text) {
  if (text == "auto") return kAutomaticJitterCap;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || value < 0) {
    throw Error("--jitter-cap '" + text + "': expected auto, 0 (off) or a positive ratio (e.g. 1)");
  }
  return value;
}

ContactTerms parseContactTerms(const std::string& text) {
  ContactTerms terms;
  terms.floor = terms.self = terms.stance = false;
  for (const std::string& item : internal::splitCells(text, ',')) {
    if (item == "floor") {
      terms.floor = true;
    } else if (item == "self") {
      terms.self = true;
    } else if (item == "stance") {
      terms.stance = true;
    } else if (!item.empty()) {
      throw Error("--contact-terms takes a comma list of floor, self and stance, got '" + item + "'");
    }
  }
  return terms;
}

ExportOptions parseExports(const std::string& text, int keyframe) {
  ExportOptions options;
  options.keyframe = keyframe;
  for (const std::string& item : internal::splitCells(text, ',')) {
    if (item == "all") {
      options.mot = options.poses = options.velocities = true;
    } else if (item == "mot") {
      options.mot = true;
    } else if (item == "poses") {
      options.poses = true;
    } else if (item == "velocities") {
      options.velocities = true;
    } else if (!item.empty()) {
      throw Error("unknown --export '" + item + "'; expected mot, poses, velocities or all");
    }
  }
  return options;
}

}  // namespace kinefit

namespace kinefit {

void parseImageSize(const std::string& text, int* width, int* height) {
  const std::string lower = lowercase(trim(text));
  const size_t x = lower.find('x');
  char* end = nullptr;
  const long w = x == std::string::npos ? 0 : std::strtol(lower.c_str(), &end, 10);
  const bool width_ok = x != std::string::npos && end == lower.c_str() + x;
  const long h = width_ok ? std::strtol(lower.c_str() + x + 1, &end, 10) : 0;
  if (!width_ok || x + 1 == lower.size() || *end != '\0' || w < 16 || h < 16 || w > 4096 || h > 4096) {
    throw Error("--size takes WIDTHxHEIGHT in pixels, each 16..4096 (e.g. 640x480), got '" + text + "'");
  }
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
}

RenderCamera parseRenderCamera(const std::string& text) {
  RenderCamera camera;
  const std::string lower = lowercase(trim(text));
  if (lower == "track") return camera;
  if (lower == "fixed") {
    camera.mode = RenderCamera::Mode::Fixed;
    return camera;
  }
  if (trim(text).empty()) throw Error("--camera takes track, fixed or the name of a <camera> of the model");
  camera.mode = RenderCamera::Mode::Named;
  camera.name = trim(text);
  return camera;
}

}  // namespace kinefit
