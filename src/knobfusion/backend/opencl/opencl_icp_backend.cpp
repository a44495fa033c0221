#include "knobfusion/backend/opencl/opencl_icp_backend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

namespace {
constexpr int kTerms = 30;
}

OpenClIcpBackend::OpenClIcpBackend(std::shared_ptr<ClDevice> device, KnobSet knobs, int width,
                                   int height)
    : device_(std::move(device)), knobs_(std::move(knobs)), width_(width), height_(height) {
  validate_knob_set(knobs_);
  if (const auto objection = device_objection(knobs_, device_->limits(), width, height))
    throw Error(
        fmt::format("knob set {} cannot run on this device: {}", knobs_.to_string(), *objection));
  // Enough groups to fill the device a few times over (four per compute unit, at most 256);
  // each writes one partial. A level gets fewer when it has fewer pixels (groups_for).
  max_groups_ = std::clamp<std::size_t>(4 * std::size_t{device_->info().compute_units}, 1, 256);
  try {
    cl::Context& ctx = device_->context();
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    depth_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(float) * pixels);
    depth_normals_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(cl_float4) * pixels);
    model_points_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(cl_float4) * pixels);
    model_normals_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(cl_float4) * pixels);
    partials_ = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, sizeof(float) * kTerms * groups_for(pixels));
    for (cl::Buffer* b : {&photo_depth_, &intensity_, &intensity_V_, &grad_x_V_, &grad_y_V_})
      *b = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(float) * pixels);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "allocating the ICP buffers");
  }
}

const BuiltProgram& OpenClIcpBackend::program() {
  if (program_ == nullptr) {
    const std::string options = "-cl-fp32-correctly-rounded-divide-sqrt " +
                                knobs_.cl_defines(device_->limits().is_intel_fpga);
    program_ = &device_->programs().get("icp.cl", options);
  }
  return *program_;
}

namespace {
cl::Kernel& created(cl::Kernel& kernel, const BuiltProgram& program, const char* name) {
  if (kernel() == nullptr) {
    try {
      kernel = cl::Kernel(program.program, name);
    } catch (const cl::Error& e) {
      throw_cl_error(e, fmt::format("creating kernel {}", name));
    }
  }
  return kernel;
}
}  // namespace

cl::Kernel& OpenClIcpBackend::kernel() {
  return created(kernel_, program(), "icp_terms");
}

cl::Kernel& OpenClIcpBackend::photometric_kernel() {
  return created(photometric_kernel_, program(), "photometric_terms");
}

void OpenClIcpBackend::upload(const IcpLevelData& level) {
  if (level.data_version != 0 && level.data_version == uploaded_version_) return;
  const std::size_t n = level.depth_m->size(), m = level.model_points_W->size();
  if (level.depth_m->width() > width_ || level.depth_m->height() > height_ ||
      m > static_cast<std::size_t>(width_) * height_)
    throw Error(fmt::format("OpenCL ICP built for {}x{} got a {}x{} level", width_, height_,
                            level.depth_m->width(), level.depth_m->height()));
  cl::CommandQueue& q = device_->queue();
  q.enqueueWriteBuffer(depth_, CL_FALSE, 0, sizeof(float) * n, level.depth_m->data());
  if (level.normals_C != nullptr)
    q.enqueueWriteBuffer(depth_normals_, CL_FALSE, 0, sizeof(cl_float4) * n,
                         level.normals_C->data());
  q.enqueueWriteBuffer(model_points_, CL_FALSE, 0, sizeof(cl_float4) * m,
                       level.model_points_W->data());
  q.enqueueWriteBuffer(model_normals_, CL_FALSE, 0, sizeof(cl_float4) * m,
                       level.model_normals_W->data());
  uploaded_version_ = level.data_version;
}

void OpenClIcpBackend::upload(const PhotometricLevelData& level) {
  if (level.data_version != 0 && level.data_version == photo_uploaded_version_) return;
  const std::size_t n = level.depth_m->size(), m = level.intensity_V->size();
  const std::size_t capacity = static_cast<std::size_t>(width_) * height_;
  if (n > capacity || m > capacity || level.intensity->size() != n || level.grad_x_V->size() != m ||
      level.grad_y_V->size() != m)
    throw Error(fmt::format(
        "OpenCL photometric pass built for {}x{} got a {}x{} frame and a {}x{} reference", width_,
        height_, level.depth_m->width(), level.depth_m->height(), level.intensity_V->width(),
        level.intensity_V->height()));
  cl::CommandQueue& q = device_->queue();
  q.enqueueWriteBuffer(photo_depth_, CL_FALSE, 0, sizeof(float) * n, level.depth_m->data());
  q.enqueueWriteBuffer(intensity_, CL_FALSE, 0, sizeof(float) * n, level.intensity->data());
  q.enqueueWriteBuffer(intensity_V_, CL_FALSE, 0, sizeof(float) * m, level.intensity_V->data());
  q.enqueueWriteBuffer(grad_x_V_, CL_FALSE, 0, sizeof(float) * m, level.grad_x_V->data());
  q.enqueueWriteBuffer(grad_y_V_, CL_FALSE, 0, sizeof(float) * m, level.grad_y_V->data());
  photo_uploaded_version_ = level.data_version;
}

// Groups for a level of `pixels`: no more than its pixels fill. The work-items of a group that
// has no pixel would still run the group's local-memory reduction, which on a CPU device costs
// as much as the pixels (every coarse level of the pyramid paid for the finest one's groups).
std::size_t OpenClIcpBackend::groups_for(std::size_t pixels) const {
  if (!knobs_.get("use_wi")) return 1;
  // A work-item takes pixel_vector pixels a step.
  const std::size_t per_group = static_cast<std::size_t>(knobs_.get("wg_size")) *
                                static_cast<std::size_t>(knobs_.get("pixel_vector"));
  return std::max<std::size_t>(1, std::min(max_groups_, (pixels + per_group - 1) / per_group));
}

NormalEquations OpenClIcpBackend::reduce(cl::Kernel& k, std::size_t pixels,
                                         std::vector<double>& launches_ms) {
  const std::size_t groups = groups_for(pixels);
  std::vector<float> partials(kTerms * groups);
  cl::Event event;
  cl::CommandQueue& q = device_->queue();
  if (knobs_.get("use_wi")) {
    const std::size_t wg = static_cast<std::size_t>(knobs_.get("wg_size"));
    q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(groups * wg), cl::NDRange(wg), nullptr,
                           &event);
  } else {
    q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(1), cl::NDRange(1), nullptr, &event);
  }
  q.enqueueReadBuffer(partials_, CL_TRUE, 0, sizeof(float) * partials.size(), partials.data());
  last_kernel_ms_ = static_cast<double>(event.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                        event.getProfilingInfo<CL_PROFILING_COMMAND_START>()) /
                    1e6;
  launches_ms.push_back(last_kernel_ms_);
  NormalEquations out;
  double sum[kTerms] = {};
  for (std::size_t g = 0; g < groups; ++g)
    for (int t = 0; t < kTerms; ++t) sum[t] += partials[g * kTerms + t];
  int idx = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j <= i; ++j) {
      out.H(i, j) = sum[idx];
      out.H(j, i) = sum[idx];
      ++idx;
    }
    out.g(i) = sum[21 + i];
  }
  out.weighted_sq_residual = sum[27];
  out.sq_residual = sum[28];
  out.count = static_cast<long>(sum[29] + 0.5);
  return out;
}

NormalEquations OpenClIcpBackend::compute(const IcpLevelData& level, const Pose& T_W_C,
                                          const IcpPassSettings& settings) {
  try {
    upload(level);
    cl::Kernel& k = kernel();
    k.setArg(0, depth_);
    k.setArg(1, depth_normals_);
    k.setArg(2, level.normals_C != nullptr ? 1 : 0);
    k.setArg(3, to_kf_intrinsics(level.K));
    k.setArg(4, to_kf_pose(T_W_C));
    k.setArg(5, to_kf_pose(level.T_W_V.inverse()));
    k.setArg(6, to_kf_intrinsics(level.K_model));
    k.setArg(7, model_points_);
    k.setArg(8, model_normals_);
    k.setArg(9, settings.params);
    k.setArg(10, settings.huber_delta_m);
    k.setArg(11, settings.rotation_only ? 1 : 0);
    k.setArg(12, partials_);
    return reduce(k, level.depth_m->size(), launches_ms_);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "ICP");
  }
}

NormalEquations OpenClIcpBackend::compute_photometric(const PhotometricLevelData& level,
                                                      const Pose& T_W_C,
                                                      const kf_photometric_params& params) {
  try {
    upload(level);
    cl::Kernel& k = photometric_kernel();
    k.setArg(0, photo_depth_);
    k.setArg(1, intensity_);
    k.setArg(2, to_kf_intrinsics(level.K));
    k.setArg(3, to_kf_pose(T_W_C));
    k.setArg(4, to_kf_pose(level.T_W_V.inverse()));
    k.setArg(5, to_kf_intrinsics(level.K_V));
    k.setArg(6, intensity_V_);
    k.setArg(7, grad_x_V_);
    k.setArg(8, grad_y_V_);
    k.setArg(9, params);
    k.setArg(10, partials_);
    return reduce(k, level.depth_m->size(), photometric_launches_ms_);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "photometric pass");
  }
}

KernelReport OpenClIcpBackend::kernel_report() {
  KernelReport out;
  KernelStats& stats = out["icp_terms"];
  stats.launch_ms = launches_ms_;
  stats.cost = kernel_cost(kernel(), device_->device(), *program_);
  if (!photometric_launches_ms_.empty()) {
    KernelStats& photometric = out["photometric_terms"];
    photometric.launch_ms = photometric_launches_ms_;
    photometric.cost = kernel_cost(photometric_kernel(), device_->device(), *program_);
  }
  return out;
}

}  // namespace kf
