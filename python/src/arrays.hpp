#pragma once
// numpy <-> knobfusion images and poses for the Python module. Input checks raise TypeError
// (dtype) or ValueError (shape, size, values) naming the argument; nothing is read out of
// bounds whatever the strides.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <optional>
#include <string>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf::py {

namespace nb = nanobind;
using AnyArray = nb::ndarray<nb::numpy, nb::device::cpu>;

// HxW uint16 (times depth_scale_m) or float32 / float64 metres, any strides; one copy into
// the frame. Non-finite and negative depths are kept: preprocessing counts and drops them.
DepthImage depth_from_array(const AnyArray& depth, const PinholeIntrinsics& K,
                            double depth_scale_m);
// HxWx3 uint8, any strides; one copy.
ColorImage color_from_array(const AnyArray& color, const PinholeIntrinsics& K);
// A 4x4 rigid transform (float64 or float32); ValueError unless it is one.
Pose pose_from_array(const AnyArray& matrix, const char* name);

nb::object pose_to_array(const Pose& T);
// Arrays that own a copy of the data (numpy frees it).
nb::object float_array(const float* data, std::initializer_list<std::size_t> shape);
nb::object byte_array(const std::uint8_t* data, std::initializer_list<std::size_t> shape);
nb::object int_array(const std::int32_t* data, std::initializer_list<std::size_t> shape);

}  // namespace kf::py
