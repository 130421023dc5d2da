// The Python module kinefit._kinefit: the public C++ API (include/kinefit/) and nothing else.
// Option values are the CLI's texts, parsed by the same functions (kinefit/option_text.hpp), so a
// fit from Python and `kinefit fit` with the same options give the same qpos bit for bit. Long
// calls release the GIL; kinefit::Error becomes ValueError with the CLI's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "kinefit/kinefit.hpp"

namespace py = pybind11;

namespace kinefit::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// nlohmann::json as Python objects (dict, list, float, int, str, bool, None).
py::object toPython(const nlohmann::json& json) {
  switch (json.type()) {
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (auto it = json.begin(); it != json.end(); ++it) dict[py::str(it.key())] = toPython(it.value());
      return std::move(dict);
    }
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : json) list.append(toPython(item));
      return std::move(list);
    }
    case nlohmann::json::value_t::string: return py::str(json.get<std::string>());
    case nlohmann::json::value_t::boolean: return py::bool_(json.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(json.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(json.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(json.get<double>());
    default: return py::none();
  }
}

py::array_t<double> qposArray(const QposTrajectory& qpos) {
  py::array_t<double> array({static_cast<py::ssize_t>(qpos.rows()), static_cast<py::ssize_t>(qpos.cols())});
  std::copy(qpos.data(), qpos.data() + qpos.size(), array.mutable_data());
  return array;
}

QposTrajectory qposFromArray(const DoubleArray& array, int nq) {
  if (array.ndim() == 1) {
    if (array.shape(0) != nq) throw Error("qpos: has " + std::to_string(array.shape(0)) + " values, the model has nq " + std::to_string(nq));
    return Eigen::Map<const QposTrajectory>(array.data(), 1, nq);
  }
  if (array.ndim() != 2 || array.shape(1) != nq) {
    throw Error("qpos: expected an array of frames x nq = F x " + std::to_string(nq) + ", got shape (" +
                std::to_string(array.shape(0)) + (array.ndim() > 1 ? ", " + std::to_string(array.shape(1)) : "") +
                (array.ndim() > 2 ? ", ..." : "") + ")");
  }
  return Eigen::Map<const QposTrajectory>(array.data(), array.shape(0), nq);
}

// A prepared keypoint sequence as read_keypoints returns it.
struct Keypoints {
  KeypointInput input;
  std::string layout;
  std::vector<std::string> names;  // every keypoint of the sequence: the file's, then the layout's virtual ones
};

// An (F, J, 3) or (F, J, 4) array as a file holds it (the 4th column a confidence), NaN = missing.
KeypointSequence sequenceFromArray(const DoubleArray& array) {
  if (array.ndim() != 3 || (array.shape(2) != 3 && array.shape(2) != 4)) {
    std::string shape;
    for (py::ssize_t i = 0; i < array.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(array.shape(i));
    throw Error("keypoints: expected an array of frames x keypoints x 3 (or x 4 with a confidence), got shape (" +
                shape + ")");
  }
  KeypointSequence raw;
  raw.source = "<array>";
  raw.frames = static_cast<int>(array.shape(0));
  raw.keypoints = static_cast<int>(array.shape(1));
  const int columns = static_cast<int>(array.shape(2));
  const size_t points = static_cast<size_t>(raw.frames) * raw.keypoints;
  raw.xyz.resize(points * 3);
  const double* data = array.data();
  for (size_t i = 0; i < points; ++i) {
    for (int c = 0; c < 3; ++c) raw.xyz[3 * i + c] = data[columns * i + c];
  }
  if (columns == 4) {
    raw.confidence.resize(points);
    for (size_t i = 0; i < points; ++i) {
      raw.confidence[i] = data[4 * i + 3];
      if (raw.confidence[i] < 0) {
        throw Error("keypoints: frame " + std::to_string(i / raw.keypoints) + ", keypoint " +
                    std::to_string(i % raw.keypoints) + " has a negative confidence");
      }
      if (std::isnan(raw.confidence[i])) {
        for (int c = 0; c < 3; ++c) raw.xyz[3 * i + c] = std::nan("");
      }
    }
  }
  return raw;
}

// layout, or for "auto" the shipped layout chooseLayout picks for a named keypoint file.
std::string layoutFor(const py::object& keypoints, const std::string& model_path, const std::string& layout,
                      KeypointFormat format) {
  if (layout != "auto") return layout;
  if (!py::isinstance<py::str>(keypoints) && !py::hasattr(keypoints, "__fspath__")) {
    throw Error("layout='auto' needs a TRC or CSV file with keypoint names; an array holds them by position");
  }
  return chooseLayout(py::str(py::module_::import("os").attr("fspath")(keypoints)), model_path, format).layout;
}

// The reading options as the CLI takes them.
KeypointOptions keypointOptions(const std::string& format, const std::string& up, const std::string& units,
                                std::optional<double> fps, double min_confidence, const std::string& frames) {
  KeypointOptions options;
  options.format = parseKeypointFormat(format);
  options.up = parseUpAxis(up);
  options.metres_per_unit = parseUnits(units);
  if (fps && !(*fps > 0)) throw Error("--fps must be positive");
  options.fps = fps.value_or(0);
  options.min_confidence = min_confidence;
  options.frames = parseFrameRange(frames);
  return options;
}

// keypoints as fit and validate take them: a path, an array or a Keypoints of the same layout.
KeypointInput keypointInput(const Model& model, const py::object& keypoints, const KeypointOptions& options,
                            bool options_given) {
  if (py::isinstance<Keypoints>(keypoints)) {
    const Keypoints& given = keypoints.cast<const Keypoints&>();
    if (given.layout != model.layoutName()) {
      throw Error("keypoints were read for layout " + given.layout + ", the model's layout is " + model.layoutName());
    }
    if (options_given) throw Error("keypoints are already read: up, units, format, frames and min_confidence apply only to a path or an array");
    return given.input;
  }
  if (py::isinstance<py::str>(keypoints) || py::hasattr(keypoints, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(keypoints));
    py::gil_scoped_release release;
    return readKeypoints(model, path, options);
  }
  KeypointSequence raw = sequenceFromArray(keypoints.cast<DoubleArray>());
  if (options.fps == 0) raw.fps = 30;
  py::gil_scoped_release release;
  return prepareKeypoints(model, std::move(raw), options);
}

py::list checksList(const std::vector<CheckSummary>& checks) {
  py::list list;
  for (const CheckSummary& s : checks) {
    py::dict d;
    d["name"] = s.name;
    d["unit"] = s.unit;
    d["worst"] = s.worst;
    d["worst_frame"] = s.worst_frame;
    d["mean"] = s.mean;
    d["tested"] = s.tested;
    d["value"] = s.value;
    d["threshold"] = s.threshold;
    d["comparison"] = s.at_most ? "<=" : ">=";
    d["pass"] = s.pass;
    d["detail"] = s.detail;
    list.append(d);
  }
  return list;
}

py::array_t<double> frameColumn(const FitResult& result, double FrameResult::*field) {
  py::array_t<double> array(static_cast<py::ssize_t>(result.frames.size()));
  for (size_t f = 0; f < result.frames.size(); ++f) array.mutable_data()[f] = result.frames[f].*field;
  return array;
}

FitResult fitKeypoints(const py::object& keypoints, const std::string& model_path, const std::string& layout,
                       const std::string& up, std::optional<double> fps, const std::string& algorithm,
                       const std::string& format, const std::string& units, double min_confidence,
                       const std::string& frames, const py::object& init, const std::string& scale,
                       const std::string& ground, bool checks, bool contacts, const std::string& contact_terms,
                       int contact_sweeps, int smooth_window, int smooth_order, double temporal_lambda, double neutral_weight,
                       int max_evaluations, bool keep_spikes, const py::object& jitter_cap, bool progress) {
  FitOptions options;
  parseAlgorithm(algorithm, &options);
  options.scale = parseScale(scale);
  options.ground = parseGround(ground);
  options.contact_terms = parseContactTerms(contact_terms);
  const KeypointOptions read = keypointOptions(format, up, units, fps, min_confidence, frames);
  const bool read_given = format != "auto" || up != "z" || units != "auto" || fps || min_confidence != 0 || !frames.empty();
  const Model model = Model::load(model_path, layoutFor(keypoints, model_path, layout, read.format));
  const KeypointInput input = keypointInput(model, keypoints, read, read_given);
  std::string init_text;
  if (py::isinstance<py::str>(init)) {
    init_text = init.cast<std::string>();
    options.initial_qpos = readInitialPose(model, init_text);
  } else if (!init.is_none()) {
    const DoubleArray pose = init.cast<DoubleArray>();
    if (pose.ndim() != 1) throw Error("init: expected a qpos row of nq values or a keyframe spec");
    options.initial_qpos = Eigen::Map<const Eigen::VectorXd>(pose.data(), pose.shape(0));
    init_text = "<array>";
  }
  options.smooth_window = smooth_window;
  options.smooth_order = smooth_order;
  options.lambda = temporal_lambda;
  options.checks = checks;
  options.contacts = contacts;
  options.contact_sweeps = contact_sweeps;
  options.neutral_weight = neutral_weight;
  options.max_evaluations = max_evaluations;
  options.keep_spikes = keep_spikes;
  if (py::isinstance<py::str>(jitter_cap)) {
    options.jitter_cap = parseJitterCap(jitter_cap.cast<std::string>());
  } else {
    // A number (numpy's too); not None, not a bool, and a negative one is not "auto" in disguise.
    const char* expected = "jitter_cap: expected \"auto\", 0 (off) or a positive ratio";
    if (jitter_cap.is_none() || py::isinstance<py::bool_>(jitter_cap)) throw Error(expected);
    try {
      options.jitter_cap = jitter_cap.cast<double>();
    } catch (const py::cast_error&) {
      throw Error(expected);
    }
    if (!(options.jitter_cap >= 0) || !std::isfinite(options.jitter_cap)) throw Error(expected);
  }
  options.record = {{"keypoints", input.keypoints.source}, {"model", model_path},      {"layout", layout},
                    {"format", format},                   {"up", up},                 {"units", units},
                    {"units_used", input.units},          {"min_confidence", min_confidence},
                    {"frames", frames},                   {"init", init_text},        {"scale", scale},
                    {"ground", ground},                   {"interface", "python"}};
  py::gil_scoped_release release;
  return fit(model, input.keypoints, options, progress ? &std::cerr : nullptr);
}

}  // namespace
}  // namespace kinefit::python

PYBIND11_MODULE(_kinefit, m) {
  using namespace kinefit;
  using namespace kinefit::python;
  m.doc() = "kinefit: 3D keypoint sequences to joint-angle trajectories of an MJCF humanoid (the C++ library's "
            "public API; see the kinefit package for the documented functions).";
  m.attr("__version__") = version();

  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<JointInfo>(m, "Joint", "One MJCF joint as a qpos row holds it.")
      .def_readonly("name", &JointInfo::name)
      .def_readonly("type", &JointInfo::type, "'free', 'hinge' or 'slide'")
      .def_readonly("qpos", &JointInfo::qpos, "first address in a qpos row")
      .def_readonly("qpos_size", &JointInfo::qpos_size, "7 for the free joint, else 1")
      .def_readonly("limited", &JointInfo::limited)
      .def_property_readonly("range", [](const JointInfo& j) { return py::make_tuple(j.lower, j.upper); },
                             "(lower, upper) [rad, m for slides]; (-inf, inf) when not limited")
      .def("__repr__", [](const JointInfo& j) {
        return "Joint('" + j.name + "', " + j.type + ", qpos " + std::to_string(j.qpos) + ")";
      });

  py::class_<Model>(m, "Model", "An MJCF model with a keypoint layout resolved onto its sites; immutable.")
      .def(py::init([](const std::string& path, const std::string& layout) { return Model::load(path, layout); }),
           py::arg("path") = "mjcf/humanoid.xml", py::arg("layout") = "h36m17",
           "Loads an MJCF file (a path, or a shipped one such as 'mjcf/scene.xml') and resolves a layout "
           "('h36m17', 'coco17', 'body25' or a layout XML; '' for none).")
      .def_property_readonly("path", &Model::path)
      .def_property_readonly("name", &Model::name)
      .def_property_readonly("layout", &Model::layoutName)
      .def_property_readonly("nq", &Model::nq)
      .def_property_readonly("qpos_names", &Model::qposNames, "column names of a qpos row")
      .def_property_readonly("joints", &Model::joints, "every joint in qpos order")
      .def_property_readonly("joint_names",
                             [](const Model& model) {
                               std::vector<std::string> names;
                               for (const JointInfo& j : model.joints()) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("keypoint_names", &Model::keypointNames, "the layout's keypoints as a file holds them")
      .def("describe", [](const Model& model) { return describeModel(model.path(), model.layoutName()); },
           "`kinefit inspect`'s report")
      .def("__repr__", [](const Model& model) {
        return "Model('" + model.path() + "', layout='" + model.layoutName() + "', nq=" + std::to_string(model.nq()) + ")";
      });

  py::class_<Keypoints>(m, "Keypoints", "A keypoint sequence prepared for a layout: world frame, metres, z up.")
      .def_property_readonly("xyz",
                             [](const Keypoints& k) {
                               const KeypointSequence& s = k.input.keypoints;
                               py::array_t<double> a({s.frames, s.keypoints, 3});
                               std::copy(s.xyz.begin(), s.xyz.end(), a.mutable_data());
                               return a;
                             },
                             "(F, K, 3) positions [m], NaN where missing; K counts the layout's virtual keypoints too")
      .def_property_readonly("names", [](const Keypoints& k) { return k.names; })
      .def_property_readonly("fps", [](const Keypoints& k) { return k.input.keypoints.fps; })
      .def_property_readonly("frames", [](const Keypoints& k) { return k.input.keypoints.frames; })
      .def_property_readonly("first_frame", [](const Keypoints& k) { return k.input.keypoints.first_frame; })
      .def_property_readonly("units", [](const Keypoints& k) { return k.input.units; }, "the input's units")
      .def_property_readonly("layout", [](const Keypoints& k) { return k.layout; })
      .def_property_readonly("source", [](const Keypoints& k) { return k.input.keypoints.source; })
      .def_property_readonly("derived", [](const Keypoints& k) { return k.input.keypoints.derived; },
                             "keypoints the file lacks, derived from others as the layout says");

  m.def(
      "read_keypoints",
      [](const py::object& keypoints, const std::string& model_path, const std::string& layout,
         const std::string& format, const std::string& up, const std::string& units, std::optional<double> fps,
         double min_confidence, const std::string& frames) {
        const Model model = Model::load(model_path, layoutFor(keypoints, model_path, layout, parseKeypointFormat(format)));
        Keypoints result;
        result.input = keypointInput(model, keypoints, keypointOptions(format, up, units, fps, min_confidence, frames), false);
        result.layout = model.layoutName();
        result.names = model.keypointNames();
        for (const std::string& name : model.virtualKeypointNames()) result.names.push_back(name);
        return result;
      },
      py::arg("keypoints"), py::arg("model") = "mjcf/humanoid.xml", py::arg("layout") = "h36m17",
      py::arg("format") = "auto", py::arg("up") = "z", py::arg("units") = "auto", py::arg("fps") = py::none(),
      py::arg("min_confidence") = 0.0, py::arg("frames") = "", R"(Reads and prepares keypoints as `kinefit fit` does.

Args:
  keypoints: a path (.txt, .npy, .csv, .trc) or an (F, J, 3) / (F, J, 4) array of the layout's J
    keypoints in file order (4th column: confidence), NaN where missing.
  model, layout: the MJCF model and keypoint layout the keypoints are for.
  format, up, units, fps, min_confidence, frames: as `kinefit fit --format --up --units --fps
    --min-confidence --frames` ("A:B", 0-based, B excluded, negative from the end).

Returns:
  Keypoints: xyz (F, K, 3) in kinefit's world frame (metres, z up), the layout's virtual
  keypoints added; pass it to fit() as it is.)");

  py::class_<FitResult>(m, "FitResult", "What kinefit.fit returns.")
      .def_property_readonly("qpos", [](const FitResult& r) { return qposArray(r.qpos); }, "(F, nq) float64")
      .def_property_readonly("qpos_names", [](const FitResult& r) { return r.model.qposNames(); })
      .def_property_readonly("joint_names",
                             [](const FitResult& r) {
                               std::vector<std::string> names;
                               for (const JointInfo& j : r.model.joints()) names.push_back(j.name);
                               return names;
                             })
      .def_readonly("model", &FitResult::model, "the model fitted (the scaled copy with scale=...)")
      .def_readonly("fps", &FitResult::fps)
      .def_property_readonly("link_angle", [](const FitResult& r) { return frameColumn(r, &FrameResult::mean_link_angle); },
                             "(F,) mean angle between model and keypoint link vectors per frame [rad]")
      .def_property_readonly("loss", [](const FitResult& r) { return frameColumn(r, &FrameResult::loss); })
      .def_property_readonly("mean_link_angle_deg",
                             [](const FitResult& r) { return r.report["totals"]["mean_link_angle_deg"].get<double>(); })
      .def_readonly("empty_frames", &FitResult::empty_frames)
      .def_property_readonly("ground", [](const FitResult& r) { return toPython(r.report["ground"]); })
      .def_property_readonly("physics", [](const FitResult& r) { return toPython(r.report["physics"]); },
                             "the physical checks as in fit.json, None with checks=False")
      .def_property_readonly("checks", [](const FitResult& r) { return checksList(r.checks); })
      .def_property_readonly("report", [](const FitResult& r) { return toPython(r.report); }, "fit.json as a dict")
      .def(
          "write",
          [](const FitResult& r, const py::object& dir, const std::string& export_list, int keyframe) {
            const std::string path = py::str(py::module_::import("os").attr("fspath")(dir));
            const ExportOptions exports = parseExports(export_list, keyframe);
            py::gil_scoped_release release;
            writeFitOutputs(path, r, exports);
          },
          py::arg("dir"), py::arg("export") = "", py::arg("keyframe") = -1,
          "Writes qpos.csv, qpos.npy, fit.json (and model_scaled.xml, the exports) as `kinefit fit` does.");

  m.def("fit", &fitKeypoints, py::arg("keypoints"), py::arg("model") = "mjcf/humanoid.xml",
        py::arg("layout") = "h36m17", py::arg("up") = "z", py::arg("fps") = py::none(),
        py::arg("algorithm") = "sequence", py::arg("format") = "auto", py::arg("units") = "auto",
        py::arg("min_confidence") = 0.0, py::arg("frames") = "", py::arg("init") = py::none(),
        py::arg("scale") = "none", py::arg("ground") = "auto", py::arg("checks") = true, py::arg("contacts") = false,
        py::arg("contact_terms") = "floor,self,stance", py::arg("contact_sweeps") = 16, py::arg("smooth_window") = 0, py::arg("smooth_order") = 2,
        py::arg("temporal_lambda") = 0.5, py::arg("neutral_weight") = 1e-3, py::arg("max_evaluations") = 400,
        py::arg("keep_spikes") = false, py::arg("jitter_cap") = "auto", py::arg("progress") = false, R"(Fits keypoints to the model, as `kinefit fit` does.

Args:
  keypoints: a path, an (F, J, 3) / (F, J, 4) array (J = the layout's keypoints in file order,
    4th column a confidence, NaN = missing) or a Keypoints from read_keypoints.
  model: MJCF path or shipped name ("mjcf/humanoid.xml", "mjcf/scene.xml").
  layout: "h36m17", "coco17", "body25" or a layout XML.
  up: the input's up axis ("z", "-y" for MotionBERT and camera space, "y" for TRC).
  fps: frames per second (default: the file's rate, else 30).
  algorithm: "sequence" (default), "frame", or the paper's "1a", "1b", "2_M".
  jitter_cap: "auto" (default), 0 (off) or a ratio, as --jitter-cap.
  Every other argument is the CLI option of the same name (temporal_lambda is --lambda);
  progress=True prints frames done, frames/s and time left on stderr.

Returns:
  FitResult: qpos (F, nq), qpos_names, joint_names, link_angle (F,) [rad], ground and physics
  (dicts as in fit.json), report (all of fit.json), model, write(dir).

Raises:
  kinefit.Error (a ValueError) with the CLI's one-line message for bad input.

The GIL is released while fitting, so threads fit in parallel.)");

  py::class_<Validation>(m, "Validation", "What kinefit.validate returns.")
      .def_property_readonly("passed", &Validation::pass)
      .def_readonly("failed", &Validation::failed)
      .def_readonly("floor", &Validation::floor)
      .def_property_readonly("checks", [](const Validation& v) { return checksList(v.checks); })
      .def_property_readonly("report", [](const Validation& v) { return toPython(v.report); }, "validation.json as a dict")
      .def(
          "write",
          [](const Validation& v, const py::object& path) {
            writeValidation(py::str(py::module_::import("os").attr("fspath")(path)), v);
          },
          py::arg("path"));

  m.def(
      "validate",
      [](const py::object& qpos, const std::string& model_path, const py::object& keypoints, const std::string& layout,
         const std::string& format, const std::string& up, double fps, const std::string& ground,
         double foot_contact_tolerance, const py::dict& thresholds) {
        ValidateOptions options;
        options.fps = fps;
        options.ground = parseGround(ground);
        options.foot_contact_tolerance = foot_contact_tolerance;
        CheckThresholds& t = options.thresholds;
        const std::vector<std::pair<const char*, double*>> names = {
            {"max_floor_penetration", &t.max_floor_penetration}, {"max_self_penetration", &t.max_self_penetration},
            {"max_float", &t.max_mean_float},                    {"skating_speed", &t.skating_speed},
            {"max_skating_ratio", &t.max_skating_ratio},         {"max_jitter", &t.max_mean_jitter},
            {"joint_range_tolerance", &t.joint_range_tolerance}, {"max_link_angle", &t.max_mean_link_angle},
            {"max_jitter_ratio", &t.max_jitter_ratio}, {"jitter_floor", &t.jitter_floor}};
        for (const auto& [key, value] : thresholds) {
          const std::string name = py::str(key);
          auto it = std::find_if(names.begin(), names.end(), [&](const auto& n) { return name == n.first; });
          if (it == names.end()) {
            std::string valid;
            for (const auto& n : names) valid += std::string(valid.empty() ? "" : ", ") + n.first;
            throw Error("validate: unknown threshold '" + name + "'; expected " + valid);
          }
          *it->second = value.cast<double>();
        }
        const Model model = Model::load(model_path, keypoints.is_none() ? "" : layout);
        QposTrajectory trajectory;
        if (py::isinstance<py::str>(qpos) || py::hasattr(qpos, "__fspath__")) {
          trajectory = readQpos(model, py::str(py::module_::import("os").attr("fspath")(qpos))).qpos;
        } else {
          trajectory = qposFromArray(qpos.cast<DoubleArray>(), model.nq());
        }
        KeypointInput input;
        if (!keypoints.is_none()) {
          input = keypointInput(model, keypoints, keypointOptions(format, up, "auto", fps, 0, ""),
                                format != "auto" || up != "z");
        }
        py::gil_scoped_release release;
        return validate(model, trajectory, keypoints.is_none() ? nullptr : &input.keypoints, options);
      },
      py::arg("qpos"), py::arg("model") = "mjcf/scene.xml", py::arg("keypoints") = py::none(),
      py::arg("layout") = "h36m17", py::arg("format") = "auto", py::arg("up") = "z", py::arg("fps") = 30.0,
      py::arg("ground") = "auto", py::arg("foot_contact_tolerance") = 0.005, py::arg("thresholds") = py::dict(),
      R"(Physical checks of a qpos trajectory, as `kinefit validate` runs them.

Args:
  qpos: an (F, nq) array or a qpos.csv / qpos.npy path.
  model: the MJCF model or scene (default "mjcf/scene.xml": the humanoid on a floor).
  keypoints: optional, adds the link-direction check (a path, an array or a Keypoints).
  ground: "auto" (the model's floor, else z = 0), "none", or a floor height [m].
  thresholds: {name: value} for max_floor_penetration, max_self_penetration, max_float,
    skating_speed, max_skating_ratio, max_jitter, joint_range_tolerance, max_link_angle.

Returns:
  Validation: passed, failed, checks (list of dicts), report (validation.json), write(path).)");
}
