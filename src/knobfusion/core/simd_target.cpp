#include "knobfusion/core/simd_target.hpp"

#include <fmt/format.h>
#include <hwy/targets.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <mutex>

#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

// The Highway target that runs each of ours (0: none on this architecture).
constexpr std::int64_t highway_target(SimdTarget t) {
  switch (t) {
#if HWY_ARCH_X86
    case SimdTarget::kBaseline:
      return HWY_SSE4;
    case SimdTarget::kAvx2:
      return HWY_AVX2;
    case SimdTarget::kAvx512:
      return HWY_AVX3;
#elif HWY_ARCH_ARM
    case SimdTarget::kBaseline:
      return HWY_NEON;
#else
    case SimdTarget::kBaseline:
      return HWY_STATIC_TARGET;
#endif
    default:
      return 0;
  }
}

constexpr std::array<SimdTarget, 4> kAll = {SimdTarget::kScalar, SimdTarget::kBaseline,
                                            SimdTarget::kAvx2, SimdTarget::kAvx512};

std::mutex g_mutex;
std::atomic<bool> g_selected{false};
std::atomic<SimdTarget> g_active{SimdTarget::kScalar};

// What the CPU (and OS) can run, read once before any selection restricts Highway's mask.
std::int64_t cpu_targets() {
  static const std::int64_t targets = [] {
    hwy::SetSupportedTargetsForTest(0);
    return hwy::SupportedTargets();
  }();
  return targets;
}

// HWY_TARGETS: what this binary holds code for.
bool runs_here(SimdTarget t) {
  if (t == SimdTarget::kScalar) return true;
  const std::int64_t h = highway_target(t);
  return h != 0 && (h & HWY_TARGETS) != 0 && (cpu_targets() & h) != 0;
}

SimdTarget best_here() {
  SimdTarget best = SimdTarget::kScalar;
  for (SimdTarget t : kAll)
    if (runs_here(t)) best = t;
  return best;
}

// Caller holds g_mutex.
void apply(SimdTarget t) {
  // Highway picks the best target of the mask: the chosen one, or for the scalar reference the
  // baseline (the lane code is not called then).
  const SimdTarget lane = t == SimdTarget::kScalar ? SimdTarget::kBaseline : t;
  hwy::SetSupportedTargetsForTest(highway_target(lane));
  g_active.store(t);
  g_selected.store(true);
}

// Caller holds g_mutex.
SimdTarget parse(std::string_view name) {
  if (name.empty() || name == "auto") return best_here();
  for (SimdTarget t : kAll)
    if (simd_target_name(t) == name) {
      if (!runs_here(t))
        throw Error(
            fmt::format("SIMD target '{}' cannot run here: this {} CPU and build support {}", name,
                        HWY_ARCH_X86 ? "x86-64" : (HWY_ARCH_ARM ? "ARM" : "other"), [] {
                          std::string list;
                          for (SimdTarget s : supported_simd_targets())
                            list += (list.empty() ? "" : ", ") + std::string(simd_target_name(s));
                          return list;
                        }()));
      return t;
    }
  throw Error(fmt::format(
      "unknown SIMD target '{}' (expected auto, avx512, avx2, baseline or scalar)", name));
}

}  // namespace

std::string_view simd_target_name(SimdTarget target) {
  switch (target) {
    case SimdTarget::kScalar:
      return "scalar";
    case SimdTarget::kBaseline:
      return "baseline";
    case SimdTarget::kAvx2:
      return "avx2";
    case SimdTarget::kAvx512:
      return "avx512";
  }
  return "?";
}

std::vector<SimdTarget> supported_simd_targets() {
  std::vector<SimdTarget> out;
  for (SimdTarget t : kAll)
    if (runs_here(t)) out.push_back(t);
  return out;
}

void select_simd_target(std::string_view name) {
  std::lock_guard lock(g_mutex);
  const SimdTarget t = parse(name);
  apply(t);
}

SimdTarget active_simd_target() {
  if (!g_selected.load()) {
    std::lock_guard lock(g_mutex);
    if (!g_selected.load()) {
      const char* env = std::getenv("KF_SIMD");
      try {
        apply(parse(env != nullptr ? env : ""));
      } catch (const Error& e) {
        throw Error(fmt::format("KF_SIMD: {}", e.what()));
      }
    }
  }
  return g_active.load();
}

std::string active_simd_description() {
  const SimdTarget t = active_simd_target();
  if (t == SimdTarget::kScalar) return "scalar (the shared/ reference loops)";
  return fmt::format("{} (Highway {})", simd_target_name(t), hwy::TargetName(highway_target(t)));
}

bool simd_use_scalar() {
  return active_simd_target() == SimdTarget::kScalar;
}

}  // namespace kf
