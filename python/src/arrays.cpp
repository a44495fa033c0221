#include "arrays.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

namespace kf::py {
namespace {

std::string shape_text(const AnyArray& a) {
  std::string s = "(";
  for (std::size_t i = 0; i < a.ndim(); ++i) s += fmt::format("{}{}", i ? ", " : "", a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void require_image_shape(const AnyArray& a, const char* name, const PinholeIntrinsics& K,
                         std::size_t ndim, std::size_t channels) {
  const bool ok = a.ndim() == ndim && a.shape(0) == static_cast<std::size_t>(K.height) &&
                  a.shape(1) == static_cast<std::size_t>(K.width) &&
                  (ndim == 2 || a.shape(2) == channels);
  if (!ok)
    throw nb::value_error(
        fmt::format("{}: shape {} does not match the intrinsics: expected ({}, {}{})", name,
                    shape_text(a), K.height, K.width,
                    ndim == 2 ? "" : fmt::format(", {}", channels))
            .c_str());
}

// Element (y, x[, c]) of a strided array (strides in elements).
template <class T>
T element(const AnyArray& a, std::size_t y, std::size_t x, std::size_t c = 0) {
  const T* base = static_cast<const T*>(a.data());
  std::int64_t offset =
      static_cast<std::int64_t>(y) * a.stride(0) + static_cast<std::int64_t>(x) * a.stride(1);
  if (a.ndim() == 3) offset += static_cast<std::int64_t>(c) * a.stride(2);
  return base[offset];
}

template <class T>
void copy_depth(const AnyArray& a, DepthImage& out, double scale) {
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      // NaN, inf and negative readings pass through: preprocessing drops and counts them.
      out.at(x, y) = static_cast<float>(static_cast<double>(element<T>(a, y, x)) * scale);
    }
}

template <class T>
nb::object owned_array(const T* data, std::initializer_list<std::size_t> shape) {
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  auto copy = std::make_unique<T[]>(n);
  if (n) std::memcpy(copy.get(), data, n * sizeof(T));
  T* raw = copy.release();
  nb::capsule owner(raw, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T>(raw, shape.size(), shape.begin(), owner));
}

}  // namespace

DepthImage depth_from_array(const AnyArray& depth, const PinholeIntrinsics& K,
                            double depth_scale_m) {
  require_image_shape(depth, "depth", K, 2, 1);
  DepthImage out(K.width, K.height);
  if (depth.dtype() == nb::dtype<std::uint16_t>()) {
    if (!(std::isfinite(depth_scale_m) && depth_scale_m > 0))
      throw nb::value_error(
          fmt::format("depth_scale_m: {} is not a positive finite scale", depth_scale_m).c_str());
    copy_depth<std::uint16_t>(depth, out, depth_scale_m);
  } else if (depth.dtype() == nb::dtype<float>()) {
    copy_depth<float>(depth, out, 1.0);
  } else if (depth.dtype() == nb::dtype<double>()) {
    copy_depth<double>(depth, out, 1.0);
  } else {
    throw nb::type_error(
        "depth: dtype must be uint16 (with depth_scale_m), float32 or float64 (metres)");
  }
  return out;
}

ColorImage color_from_array(const AnyArray& color, const PinholeIntrinsics& K) {
  if (color.dtype() != nb::dtype<std::uint8_t>())
    throw nb::type_error("color: dtype must be uint8 (HxWx3 RGB)");
  require_image_shape(color, "color", K, 3, 3);
  ColorImage out(K.width, K.height);
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x)
      out.at(x, y) =
          Rgb8{element<std::uint8_t>(color, y, x, 0), element<std::uint8_t>(color, y, x, 1),
               element<std::uint8_t>(color, y, x, 2)};
  return out;
}

Pose pose_from_array(const AnyArray& m, const char* name) {
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4)
    throw nb::value_error(fmt::format("{}: shape {} is not (4, 4)", name, shape_text(m)).c_str());
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      if (m.dtype() == nb::dtype<double>()) {
        T(r, c) = element<double>(m, r, c);
      } else if (m.dtype() == nb::dtype<float>()) {
        T(r, c) = element<float>(m, r, c);
      } else {
        throw nb::type_error(fmt::format("{}: dtype must be float64 or float32", name).c_str());
      }
    }
  Pose pose;
  pose.matrix() = T;
  const bool last_row = (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() < 1e-9;
  if (!T.allFinite() || !last_row || T.topLeftCorner<3, 3>().determinant() <= 0 ||
      !is_valid_pose(pose, 1e-5))
    throw nb::value_error(
        fmt::format("{}: not a rigid transform (rotation not orthonormal with det 1, last row "
                    "not 0 0 0 1, or non-finite)",
                    name)
            .c_str());
  return pose;
}

nb::object pose_to_array(const Pose& T) {
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = T.matrix();
  return owned_array<double>(m.data(), {4, 4});
}

nb::object float_array(const float* data, std::initializer_list<std::size_t> shape) {
  return owned_array<float>(data, shape);
}
nb::object byte_array(const std::uint8_t* data, std::initializer_list<std::size_t> shape) {
  return owned_array<std::uint8_t>(data, shape);
}
nb::object int_array(const std::int32_t* data, std::initializer_list<std::size_t> shape) {
  return owned_array<std::int32_t>(data, shape);
}

}  // namespace kf::py
