#include "knobfusion/io/trajectory_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/text_table.hpp"

namespace kf {

Trajectory read_tum_trajectory(const std::string& path) {
  const auto rows = read_text_table(path);
  if (rows.empty()) throw InputError(path, "no poses in trajectory file");
  Trajectory out;
  out.reserve(rows.size());
  for (const TextRow& row : rows) {
    require_fields(path, row, 8, "timestamp tx ty tz qx qy qz qw");
    static const char* names[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = parse_finite_double(path, row, i, names[i]);
    const double qnorm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (qnorm < 1e-6) throw InputError(path, row.line, "quaternion has zero norm");
    if (!out.empty() && v[0] <= out.back().timestamp_s)
      throw InputError(path, row.line,
                       fmt::format("timestamps not increasing ({:.6f} after {:.6f})", v[0],
                                   out.back().timestamp_s));
    out.push_back({v[0], pose_from_tum(v[1], v[2], v[3], v[4], v[5], v[6], v[7])});
  }
  return out;
}

void write_tum_trajectory(const std::string& path, const Trajectory& trajectory) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path));
  std::fprintf(f.get(), "# timestamp tx ty tz qx qy qz qw (T_W_C, metres)\n");
  for (const StampedPose& p : trajectory) {
    const Eigen::Quaterniond q(p.T_W_C.linear());
    const Eigen::Vector3d t = p.T_W_C.translation();
    std::fprintf(f.get(), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.timestamp_s, t.x(), t.y(),
                 t.z(), q.x(), q.y(), q.z(), q.w());
  }
  if (std::ferror(f.get())) throw Error(fmt::format("{}: write error", path));
}

std::optional<Pose> interpolate_pose(const Trajectory& trajectory, double t, double max_gap_s) {
  if (trajectory.empty()) return std::nullopt;
  const auto after =
      std::lower_bound(trajectory.begin(), trajectory.end(), t,
                       [](const StampedPose& p, double time) { return p.timestamp_s < time; });
  if (after == trajectory.end()) {
    const StampedPose& last = trajectory.back();
    if (t - last.timestamp_s <= max_gap_s) return last.T_W_C;
    return std::nullopt;
  }
  if (after == trajectory.begin()) {
    if (after->timestamp_s - t <= max_gap_s) return after->T_W_C;
    return std::nullopt;
  }
  const StampedPose& b = *after;
  const StampedPose& a = *(after - 1);
  if (std::min(t - a.timestamp_s, b.timestamp_s - t) > max_gap_s) return std::nullopt;
  const double s = (t - a.timestamp_s) / (b.timestamp_s - a.timestamp_s);
  const Eigen::Quaterniond qa(a.T_W_C.linear()), qb(b.T_W_C.linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(s, qb).toRotationMatrix();
  out.translation() = (1 - s) * a.T_W_C.translation() + s * b.T_W_C.translation();
  return out;
}

}  // namespace kf
