#include "knobfusion/io/camera_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "knobfusion/core/error.hpp"

namespace kf {
namespace {

using nlohmann::json;

const std::vector<std::string> kCameraKeys = {"fx", "fy", "cx", "cy"};
const std::vector<std::string> kOptionalKeys = {"width", "height", "depth_scale", "frame_rate"};

double number(const std::string& path, const json& j, const std::string& key, bool positive) {
  const json& v = j.at(key);
  if (!v.is_number())
    throw InputError(path, fmt::format("'{}' must be a number, found {}", key, v.dump()));
  const double x = v.get<double>();
  if (!std::isfinite(x) || (positive && !(x > 0)))
    throw InputError(path, fmt::format("'{}' must be {}finite, found {}", key,
                                       positive ? "positive and " : "", x));
  return x;
}

int pixels(const std::string& path, const json& j, const std::string& key) {
  const double x = number(path, j, key, true);
  if (x != std::floor(x) || x > 1 << 15)
    throw InputError(path, fmt::format("'{}' must be a whole number of pixels, found {}", key, x));
  return static_cast<int>(x);
}

}  // namespace

CameraSpec read_camera_file(const std::string& path, const std::vector<std::string>& required) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path, fmt::format("not valid JSON: {}", e.what()));
  }
  if (!j.is_object()) throw InputError(path, "expected a JSON object");
  std::vector<std::string> must = kCameraKeys;
  must.insert(must.end(), required.begin(), required.end());
  for (const std::string& key : must)
    if (!j.contains(key))
      throw InputError(path,
                       fmt::format("missing key '{}' (required: {})", key, fmt::join(must, ", ")));
  for (const auto& item : j.items()) {
    const auto known = [&](const std::vector<std::string>& keys) {
      return std::find(keys.begin(), keys.end(), item.key()) != keys.end();
    };
    if (!known(kCameraKeys) && !known(kOptionalKeys))
      throw InputError(path,
                       fmt::format("unknown key '{}' (allowed: {}, {})", item.key(),
                                   fmt::join(kCameraKeys, ", "), fmt::join(kOptionalKeys, ", ")));
  }
  CameraSpec c;
  c.fx = static_cast<float>(number(path, j, "fx", true));
  c.fy = static_cast<float>(number(path, j, "fy", true));
  c.cx = static_cast<float>(number(path, j, "cx", false));
  c.cy = static_cast<float>(number(path, j, "cy", false));
  if (j.contains("width") != j.contains("height"))
    throw InputError(path, "give both 'width' and 'height', or neither (the images' size)");
  if (j.contains("width")) {
    c.width = pixels(path, j, "width");
    c.height = pixels(path, j, "height");
  }
  if (j.contains("depth_scale")) c.depth_scale = number(path, j, "depth_scale", true);
  if (j.contains("frame_rate")) c.frame_rate_hz = number(path, j, "frame_rate", true);
  c.source = path;
  return c;
}

CameraSpec parse_camera_flag(const std::string& text) {
  std::vector<double> values;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string field = text.substr(at, comma - at);
    double v = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (field.empty() || ec != std::errc() || end != field.data() + field.size() ||
        !std::isfinite(v))
      throw Error(
          fmt::format("--camera {}: '{}' is not a number (expected "
                      "fx,fy,cx,cy[,depth_scale])",
                      text, field));
    values.push_back(v);
    at = comma + 1;
  }
  if (values.size() != 4 && values.size() != 5)
    throw Error(fmt::format("--camera {}: {} values, expected fx,fy,cx,cy[,depth_scale]", text,
                            values.size()));
  if (!(values[0] > 0) || !(values[1] > 0) || (values.size() == 5 && !(values[4] > 0)))
    throw Error(fmt::format("--camera {}: fx, fy and depth_scale must be positive", text));
  CameraSpec c;
  c.fx = static_cast<float>(values[0]);
  c.fy = static_cast<float>(values[1]);
  c.cx = static_cast<float>(values[2]);
  c.cy = static_cast<float>(values[3]);
  if (values.size() == 5) c.depth_scale = values[4];
  c.source = "--camera " + text;
  return c;
}

PinholeIntrinsics intrinsics_of(const CameraSpec& spec, int width, int height) {
  PinholeIntrinsics K;
  K.width = spec.width > 0 ? spec.width : width;
  K.height = spec.height > 0 ? spec.height : height;
  K.fx = spec.fx, K.fy = spec.fy, K.cx = spec.cx, K.cy = spec.cy;
  return K;
}

}  // namespace kf
