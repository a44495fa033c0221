// knobfusion._core: the SLAM core for Python (nanobind). The Python package (python/knobfusion)
// wraps it; names and shapes are documented there and in docs/python.md.
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <nlohmann/json.hpp>

#include "arrays.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/eval/ate.hpp"
#include "knobfusion/eval/eval_json.hpp"
#include "knobfusion/eval/rpe.hpp"
#include "knobfusion/io/camera_file.hpp"
#include "knobfusion/io/ply_writer.hpp"
#include "knobfusion/io/trajectory_io.hpp"
#include "knobfusion/pipeline/config_json.hpp"
#include "knobfusion/pipeline/open_input.hpp"
#include "knobfusion/pipeline/render.hpp"
#include "py_pipeline.hpp"

#ifdef KF_HAVE_OPENCL
#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/backend/opencl/knobs/knob_space_export.hpp"
#include "knobfusion/backend/opencl/knobs/presets.hpp"
#endif

namespace nb = nanobind;
using namespace nb::literals;

namespace kf::py {
namespace {

PinholeIntrinsics make_intrinsics(int width, int height, double fx, double fy, double cx,
                                  double cy) {
  for (const auto& [name, v] : {std::pair{"fx", fx}, {"fy", fy}, {"cx", cx}, {"cy", cy}})
    if (!std::isfinite(v)) throw nb::value_error((std::string(name) + ": must be finite").c_str());
  if (width <= 0 || height <= 0) throw nb::value_error("width, height: must be positive");
  if (fx <= 0 || fy <= 0) throw nb::value_error("fx, fy: must be positive");
  PinholeIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = static_cast<float>(fx);
  K.fy = static_cast<float>(fy);
  K.cx = static_cast<float>(cx);
  K.cy = static_cast<float>(cy);
  return K;
}

std::string default_settings_json() {
  return to_json_value(PipelineConfig{}).dump();
}

// Applies `overrides` (JSON) onto the defaults, validates, and returns the full settings.
std::string resolve_settings_json(const std::string& overrides) {
  PipelineConfig config;
  apply_json(config, nlohmann::json::parse(overrides), "settings");
  validate(config);
  return to_json_value(config).dump();
}

Trajectory trajectory_from_arrays(const AnyArray& timestamps, const AnyArray& poses,
                                  const char* name) {
  if (timestamps.ndim() != 1 || timestamps.dtype() != nb::dtype<double>())
    throw nb::type_error((std::string(name) + ": timestamps must be a 1-D float64 array").c_str());
  if (poses.ndim() != 3 || poses.shape(0) != timestamps.shape(0) || poses.shape(1) != 4 ||
      poses.shape(2) != 4 || poses.dtype() != nb::dtype<double>())
    throw nb::value_error(
        (std::string(name) + ": poses must be a float64 array of shape (N, 4, 4), N timestamps")
            .c_str());
  Trajectory t;
  const auto* ts = static_cast<const double*>(timestamps.data());
  const auto* p = static_cast<const double*>(poses.data());
  for (std::size_t i = 0; i < timestamps.shape(0); ++i) {
    StampedPose s;
    s.timestamp_s = ts[i * timestamps.stride(0)];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        s.T_W_C.matrix()(r, c) = p[i * poses.stride(0) + r * poses.stride(1) + c * poses.stride(2)];
    t.push_back(s);
  }
  return t;
}

nb::tuple trajectory_to_arrays(const Trajectory& t) {
  std::vector<double> ts(t.size()), poses(t.size() * 16);
  for (std::size_t i = 0; i < t.size(); ++i) {
    ts[i] = t[i].timestamp_s;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses[i * 16 + r * 4 + c] = t[i].T_W_C.matrix()(r, c);
  }
  auto make = [](std::vector<double> v, std::initializer_list<std::size_t> shape) {
    auto* raw = new std::vector<double>(std::move(v));
    nb::capsule owner(raw, [](void* q) noexcept { delete static_cast<std::vector<double>*>(q); });
    return nb::cast(
        nb::ndarray<nb::numpy, double>(raw->data(), shape.size(), shape.begin(), owner));
  };
  return nb::make_tuple(make(std::move(ts), {t.size()}), make(std::move(poses), {t.size(), 4, 4}));
}

nb::object map_to_array(const Image<Float4>& map) {
  std::vector<float> xyz(map.size() * 3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Float4& p = map[i];
    const bool valid = p.w > 0;
    xyz[i * 3 + 0] = valid ? p.x : nan;
    xyz[i * 3 + 1] = valid ? p.y : nan;
    xyz[i * 3 + 2] = valid ? p.z : nan;
  }
  return float_array(xyz.data(), {static_cast<std::size_t>(map.height()),
                                  static_cast<std::size_t>(map.width()), 3});
}

nb::dict frame_result(const FrameResult& r, const PyPipeline& p) {
  nb::dict d;
  d["index"] = r.index;
  d["timestamp"] = r.timestamp_s;
  d["T_W_C"] = pose_to_array(r.T_W_C);
  d["tracked"] = r.tracked;
  d["fused"] = r.fused;
  d["skipped_reason"] = r.skipped_reason;
  d["tracking_ok"] = r.tracking.ok;
  d["tracking_failure"] = r.tracking.failure;
  d["inlier_ratio"] = r.tracking.inlier_ratio;
  d["residual_rms_m"] = r.tracking.residual_rms_m;
  d["icp_iterations"] = r.tracking.iterations;
  d["valid_pixels"] = r.preprocess.valid_pixels;
  d["invalid_readings"] = r.preprocess.invalid_readings;
  d["dropped_blocks"] = r.allocation.dropped_blocks;
  d["icp_condition"] = r.tracking.icp_condition;
  d["depth_degenerate"] = r.tracking.depth_degenerate;
  d["photometric_terms"] = r.tracking.photometric_terms;
  nb::dict ms;
  for (const auto& [stage, v] : p.last_stage_ms()) ms[stage.c_str()] = v;
  d["stage_ms"] = ms;
  return d;
}

nb::tuple mesh_arrays(const Mesh& m) {
  const std::size_t nv = m.vertices.size(), nt = m.triangles.size();
  std::vector<float> v(nv * 3), n(m.normals.size() * 3);
  std::vector<std::uint8_t> c(m.colors.size() * 3);
  std::vector<std::int32_t> t(nt * 3);
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) v[i * 3 + k] = m.vertices[i][k];
  for (std::size_t i = 0; i < m.normals.size(); ++i)
    for (int k = 0; k < 3; ++k) n[i * 3 + k] = m.normals[i][k];
  for (std::size_t i = 0; i < m.colors.size(); ++i) {
    c[i * 3] = m.colors[i].r;
    c[i * 3 + 1] = m.colors[i].g;
    c[i * 3 + 2] = m.colors[i].b;
  }
  for (std::size_t i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) t[i * 3 + k] = static_cast<std::int32_t>(m.triangles[i][k]);
  nb::object normals = m.normals.empty() ? nb::none() : float_array(n.data(), {nv, 3});
  nb::object colors = m.colors.empty() ? nb::none() : byte_array(c.data(), {nv, 3});
  return nb::make_tuple(float_array(v.data(), {nv, 3}), int_array(t.data(), {nt, 3}), normals,
                        colors);
}

class PyDataset {
 public:
  PyDataset(const std::string& spec, bool half_resolution, bool color,
            const std::string& intrinsics, const std::string& camera) {
    DatasetOptions options;
    options.half_resolution = half_resolution;
    options.load_color = color;
    options.intrinsics_preset = intrinsics;
    if (!camera.empty()) options.camera = parse_camera_flag(camera);
    sequence_ = open_input(spec, options);
  }
  std::string intrinsics_source() const { return sequence_->intrinsics_source(); }
  std::size_t size() const { return sequence_->size(); }
  std::string name() const { return sequence_->name(); }
  PinholeIntrinsics intrinsics() const { return sequence_->intrinsics(); }
  nb::dict frame(std::size_t i) const {
    if (i >= sequence_->size())
      throw nb::index_error(("frame " + std::to_string(i) + " of a dataset of " +
                             std::to_string(sequence_->size()) + " frames")
                                .c_str());
    RgbdFrame f;
    {
      nb::gil_scoped_release release;
      f = sequence_->load(i);
    }
    nb::dict d;
    d["index"] = f.index;
    d["timestamp"] = f.timestamp_s;
    d["depth"] = float_array(f.depth_m.data(), {static_cast<std::size_t>(f.depth_m.height()),
                                                static_cast<std::size_t>(f.depth_m.width())});
    d["color"] = f.color ? byte_array(reinterpret_cast<const std::uint8_t*>(f.color->data()),
                                      {static_cast<std::size_t>(f.color->height()),
                                       static_cast<std::size_t>(f.color->width()), 3})
                         : nb::none();
    const std::optional<Pose> gt = sequence_->ground_truth_pose(i);
    d["ground_truth_T_W_C"] = gt ? pose_to_array(*gt) : nb::none();
    d["source"] = f.source;
    return d;
  }
  nb::object ground_truth() const {
    const Trajectory* gt = sequence_->ground_truth();
    return gt ? nb::object(trajectory_to_arrays(*gt)) : nb::none();
  }

 private:
  std::unique_ptr<Sequence> sequence_;
};

RgbdFrame make_frame(PyPipeline& p, const AnyArray& depth, const std::optional<AnyArray>& color,
                     std::optional<double> timestamp, double depth_scale_m) {
  RgbdFrame frame;
  frame.index = p.frames();
  if (timestamp && !std::isfinite(*timestamp)) throw nb::value_error("timestamp: must be finite");
  frame.timestamp_s = timestamp.value_or(static_cast<double>(frame.index) / 30.0);
  frame.depth_m = depth_from_array(depth, p.intrinsics(), depth_scale_m);
  if (color) frame.color = color_from_array(*color, p.intrinsics());
  return frame;
}

void bind_knobs(nb::module_& m) {
#ifdef KF_HAVE_OPENCL
  m.def("knob_spaces_json", [] {
    nlohmann::json out = nlohmann::json::array();
    for (KernelKind k : all_kernel_kinds()) out.push_back(knob_space_json(k));
    return out.dump();
  });
  m.def(
      "validate_knobs",
      [](const std::string& kernel, const std::string& text) {
        const KnobSet set = KnobSet::parse(parse_kernel_kind(kernel), text);
        validate_knob_set(set);
        return std::pair{set.to_string(), set.hash_hex()};
      },
      "kernel"_a, "knobs"_a);
  m.def("knob_presets", [] {
    std::vector<std::pair<std::string, std::vector<std::string>>> out;
    for (const KnobPreset& p : knob_presets()) {
      std::vector<std::string> sets;
      for (KernelKind k : all_kernel_kinds()) sets.push_back(p.get(k).to_string());
      out.emplace_back(p.name, sets);
    }
    return out;
  });
  m.def(
      "enumerate_knobs",
      [](const std::string& kernel, bool valid_only) {
        std::vector<std::string> out;
        for (const KnobSet& s : enumerate_knob_sets(parse_kernel_kind(kernel), valid_only))
          out.push_back(s.to_string());
        return out;
      },
      "kernel"_a, "valid_only"_a = true);
  m.attr("has_opencl") = true;
#else
  m.attr("has_opencl") = false;
#endif
}

}  // namespace
}  // namespace kf::py

using namespace kf;
using namespace kf::py;

NB_MODULE(_core, m) {
  m.doc() = "knobfusion's C++ core (see the knobfusion package for the documented API)";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const nlohmann::json::exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const kf::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  nb::class_<PinholeIntrinsics>(m, "Intrinsics")
      .def(
          "__init__",
          [](PinholeIntrinsics* self, int width, int height, double fx, double fy, double cx,
             double cy) {
            new (self) PinholeIntrinsics(make_intrinsics(width, height, fx, fy, cx, cy));
          },
          "width"_a, "height"_a, "fx"_a, "fy"_a, "cx"_a, "cy"_a)
      .def_ro("width", &PinholeIntrinsics::width)
      .def_ro("height", &PinholeIntrinsics::height)
      .def_prop_ro("fx", [](const PinholeIntrinsics& K) { return K.fx; })
      .def_prop_ro("fy", [](const PinholeIntrinsics& K) { return K.fy; })
      .def_prop_ro("cx", [](const PinholeIntrinsics& K) { return K.cx; })
      .def_prop_ro("cy", [](const PinholeIntrinsics& K) { return K.cy; })
      .def("__repr__",
           [](const PinholeIntrinsics& K) { return "Intrinsics(" + K.to_string() + ")"; })
      .def("__eq__", [](const PinholeIntrinsics& a, const PinholeIntrinsics& b) { return a == b; });

  m.def("default_settings_json", &default_settings_json);
  m.def("resolve_settings_json", &resolve_settings_json, "overrides"_a);

  nb::class_<PyPipeline>(m, "Pipeline")
      .def(nb::init<const std::string&, const PinholeIntrinsics&>(), "settings_json"_a,
           "intrinsics"_a)
      .def(
          "process",
          [](PyPipeline& p, const AnyArray& depth, const std::optional<AnyArray>& color,
             std::optional<double> timestamp, double depth_scale_m,
             const std::optional<AnyArray>& ground_truth) {
            RgbdFrame frame = make_frame(p, depth, color, timestamp, depth_scale_m);
            std::optional<Pose> gt;
            if (ground_truth) gt = pose_from_array(*ground_truth, "ground_truth_T_W_C");
            FrameResult r;
            {
              nb::gil_scoped_release release;
              r = p.process(frame, gt);
            }
            return frame_result(r, p);
          },
          "depth"_a, "color"_a = nb::none(), "timestamp"_a = nb::none(), "depth_scale_m"_a = 0.0,
          "ground_truth_T_W_C"_a = nb::none())
      .def_prop_ro("intrinsics", &PyPipeline::intrinsics)
      .def_prop_ro("frames", &PyPipeline::frames)
      .def("trajectory",
           [](PyPipeline& p) { return trajectory_to_arrays(p.pipeline().trajectory()); })
      .def("model_points",
           [](PyPipeline& p) { return map_to_array(p.pipeline().last_raycast().points_W); })
      .def("model_normals",
           [](PyPipeline& p) { return map_to_array(p.pipeline().last_raycast().normals_W); })
      .def(
          "render",
          [](PyPipeline& p, const std::optional<AnyArray>& pose) {
            RgbaImage img;
            if (pose) {
              const Pose T = pose_from_array(*pose, "T_W_C");
              nb::gil_scoped_release release;
              img = p.pipeline().render_from(T);
            } else {
              img = render_shaded(p.pipeline().last_raycast());
            }
            return byte_array(
                reinterpret_cast<const std::uint8_t*>(img.data()),
                {static_cast<std::size_t>(img.height()), static_cast<std::size_t>(img.width()), 4});
          },
          "T_W_C"_a = nb::none())
      .def("extract_mesh",
           [](PyPipeline& p) {
             Mesh mesh;
             {
               nb::gil_scoped_release release;
               mesh = p.pipeline().extract_mesh();
             }
             return mesh_arrays(mesh);
           })
      .def(
          "save_mesh",
          [](PyPipeline& p, const std::string& path) {
            nb::gil_scoped_release release;
            write_ply(path, p.pipeline().extract_mesh());
          },
          "path"_a)
      .def("report_json", &PyPipeline::report_json)
      .def(
          "save_map",
          [](PyPipeline& p, const std::string& path) {
            nb::gil_scoped_release release;
            p.pipeline().save_map(path);
          },
          "path"_a)
      .def(
          "load_map",
          [](PyPipeline& p, const std::string& path, const std::optional<AnyArray>& pose) {
            std::optional<Pose> start;
            if (pose) start = pose_from_array(*pose, "T_W_C");
            MapFileState state;
            {
              nb::gil_scoped_release release;
              state = p.pipeline().load_map(path, start);
            }
            nb::dict d;
            d["T_W_C"] = pose_to_array(state.T_W_C);
            d["timestamp"] = state.timestamp_s;
            d["frames"] = state.frames;
            return d;
          },
          "path"_a, "T_W_C"_a = nb::none());

  nb::class_<PyDataset>(m, "Dataset")
      .def(nb::init<const std::string&, bool, bool, const std::string&, const std::string&>(),
           "spec"_a, "half_resolution"_a = true, "color"_a = false, "intrinsics"_a = "",
           "camera"_a = "")
      .def("__len__", &PyDataset::size)
      .def_prop_ro("name", &PyDataset::name)
      .def_prop_ro("intrinsics", &PyDataset::intrinsics)
      .def_prop_ro("intrinsics_source", &PyDataset::intrinsics_source)
      .def("frame", &PyDataset::frame, "index"_a)
      .def("ground_truth", &PyDataset::ground_truth);

  m.def(
      "ate_json",
      [](const AnyArray& est_t, const AnyArray& est_p, const AnyArray& gt_t, const AnyArray& gt_p,
         double max_difference_s) {
        AteOptions o;
        o.max_difference_s = max_difference_s;
        return ate_json(compute_ate(trajectory_from_arrays(gt_t, gt_p, "ground_truth"),
                                    trajectory_from_arrays(est_t, est_p, "estimate"), o))
            .dump();
      },
      "est_timestamps"_a, "est_poses"_a, "gt_timestamps"_a, "gt_poses"_a,
      "max_difference_s"_a = kDefaultMaxTimeDifferenceS);
  m.def(
      "rpe_json",
      [](const AnyArray& est_t, const AnyArray& est_p, const AnyArray& gt_t, const AnyArray& gt_p,
         double delta_s) {
        RpeOptions o;
        o.delta = delta_s;
        const Trajectory gt = trajectory_from_arrays(gt_t, gt_p, "ground_truth");
        o.max_difference_s = tum_rpe_max_difference_s(gt);
        return rpe_json(compute_rpe(gt, trajectory_from_arrays(est_t, est_p, "estimate"), o), o)
            .dump();
      },
      "est_timestamps"_a, "est_poses"_a, "gt_timestamps"_a, "gt_poses"_a, "delta_s"_a = 1.0);
  m.def(
      "write_tum_trajectory",
      [](const std::string& path, const AnyArray& timestamps, const AnyArray& poses) {
        write_tum_trajectory(path, trajectory_from_arrays(timestamps, poses, "trajectory"));
      },
      "path"_a, "timestamps"_a, "poses"_a);
  m.def(
      "read_tum_trajectory",
      [](const std::string& path) { return trajectory_to_arrays(read_tum_trajectory(path)); },
      "path"_a);
  bind_knobs(m);
}
