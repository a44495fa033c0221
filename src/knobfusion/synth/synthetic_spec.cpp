#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <vector>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/scene_library.hpp"
#include "knobfusion/synth/synthetic_options.hpp"

namespace kf::synth {

namespace {

constexpr const char* kPrefix = "synthetic";
const std::vector<std::string> kKeys = {
    "scene", "trajectory", "frames", "width", "height",         "fx", "fy", "cx",
    "cy",    "noise",      "seed",   "color", "color_jitter_ms"};

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

class SpecParser {
 public:
  explicit SpecParser(const std::string& spec) : spec_(spec) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw Error("synthetic spec '" + spec_ + "': " + what);
  }

  template <class Int>
  Int integer(const std::string& key, const std::string& value, Int lo, Int hi) const {
    Int v{};
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || end != value.data() + value.size() || v < lo || v > hi) {
      fail(fmt::format("{}='{}' is not an integer in [{}, {}]", key, value, lo, hi));
    }
    return v;
  }

  float pixels(const std::string& key, const std::string& value, bool positive) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(v) ||
        (positive && v <= 0)) {
      fail(fmt::format("{}='{}' is not a {}number of pixels", key, value,
                       positive ? "positive " : ""));
    }
    return static_cast<float>(v);
  }

  double number(const std::string& key, const std::string& value, double lo, double hi) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || end != value.data() + value.size() || !(v >= lo && v <= hi)) {
      fail(fmt::format("{}='{}' is not a number in [{}, {}]", key, value, lo, hi));
    }
    return v;
  }

  bool boolean(const std::string& key, const std::string& value) const {
    if (value == "1" || value == "true" || value == "on" || value == "yes") return true;
    if (value == "0" || value == "false" || value == "off" || value == "no") return false;
    fail(key + "='" + value + "' is not a boolean (1/0, true/false, on/off, yes/no)");
  }

 private:
  const std::string& spec_;
};

bool is_scene(const std::string& word) {
  const auto names = scene_names();
  return std::find(names.begin(), names.end(), word) != names.end();
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

}  // namespace

PinholeIntrinsics default_synthetic_intrinsics() {
  PinholeIntrinsics K;
  K.width = 320;
  K.height = 240;
  K.fx = K.fy = 262.5f;
  K.cx = 159.5f;
  K.cy = 119.5f;
  return K;
}

std::string trajectory_kind_name(TrajectoryKind kind) {
  switch (kind) {
    case TrajectoryKind::kOrbit:
      return "orbit";
    case TrajectoryKind::kSlide:
      return "slide";
    case TrajectoryKind::kHandheld:
      break;
  }
  return "handheld";
}

SyntheticOptions parse_synthetic_spec(const std::string& spec) {
  const SpecParser parser(spec);
  SyntheticOptions options;
  const std::string prefix = kPrefix;
  if (spec.compare(0, prefix.size(), prefix) != 0 ||
      (spec.size() > prefix.size() && spec[prefix.size()] != ':')) {
    parser.fail("expected 'synthetic' or 'synthetic:key=value,...'");
  }
  if (spec.size() <= prefix.size() + 1) {
    if (spec.size() == prefix.size() + 1) parser.fail("nothing after ':'");
    return options;
  }

  std::set<std::string> seen;
  int width = options.intrinsics.width, height = options.intrinsics.height;
  std::optional<float> fx, fy, cx, cy;
  for (const std::string& item : split(spec.substr(prefix.size() + 1), ',')) {
    if (item.empty()) parser.fail("empty item (stray ',')");
    const std::size_t eq = item.find('=');
    std::string key, value;
    if (eq == std::string::npos) {  // a bare word: a trajectory or a scene name
      key = (item == "orbit" || item == "handheld" || item == "slide") ? "trajectory"
            : is_scene(item)                                           ? "scene"
                                                                       : "";
      if (key.empty()) {
        parser.fail("'" + item +
                    "' is neither a trajectory (orbit, handheld, slide) nor a scene (" +
                    joined(scene_names()) + ") nor key=value");
      }
      value = item;
    } else {
      key = item.substr(0, eq);
      value = item.substr(eq + 1);
    }
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
      parser.fail("unknown key '" + key + "' (known: " + joined(kKeys) + ")");
    }
    if (!seen.insert(key).second) parser.fail("'" + key + "' given twice");
    if (value.empty()) parser.fail("'" + key + "' has an empty value");

    if (key == "scene") {
      if (!is_scene(value)) {
        parser.fail("unknown scene '" + value + "' (known: " + joined(scene_names()) + ")");
      }
      options.scene = value;
    } else if (key == "trajectory") {
      if (value == "orbit") {
        options.trajectory = TrajectoryKind::kOrbit;
      } else if (value == "handheld") {
        options.trajectory = TrajectoryKind::kHandheld;
      } else if (value == "slide") {
        options.trajectory = TrajectoryKind::kSlide;
      } else {
        parser.fail("unknown trajectory '" + value + "' (known: handheld, orbit, slide)");
      }
    } else if (key == "frames") {
      options.frames = parser.integer<std::size_t>(key, value, 1, 1'000'000);
    } else if (key == "width") {
      width = parser.integer<int>(key, value, 1, 8192);
    } else if (key == "height") {
      height = parser.integer<int>(key, value, 1, 8192);
    } else if (key == "fx") {
      fx = parser.pixels(key, value, true);
    } else if (key == "fy") {
      fy = parser.pixels(key, value, true);
    } else if (key == "cx") {
      cx = parser.pixels(key, value, false);
    } else if (key == "cy") {
      cy = parser.pixels(key, value, false);
    } else if (key == "noise") {
      if (value != "kinect" && value != "none") {
        parser.fail("unknown noise '" + value + "' (known: kinect, none)");
      }
      options.noise = value == "kinect";
    } else if (key == "seed") {
      options.seed = parser.integer<std::uint64_t>(key, value, 0, UINT64_MAX);
    } else if (key == "color") {
      options.with_color = parser.boolean(key, value);
    } else if (key == "color_jitter_ms") {
      options.color_jitter_ms = parser.number(key, value, -100.0, 100.0);
    }
  }
  if (width != options.intrinsics.width || height != options.intrinsics.height) {
    options.intrinsics = options.intrinsics.resized(width, height);
  }
  if (fx) options.intrinsics.fx = *fx;
  if (fy) options.intrinsics.fy = *fy;
  if (cx) options.intrinsics.cx = *cx;
  if (cy) options.intrinsics.cy = *cy;
  return options;
}

std::string to_spec(const SyntheticOptions& o) {
  const PinholeIntrinsics& K = o.intrinsics;
  return fmt::format(
      "synthetic:scene={},trajectory={},frames={},width={},height={},fx={},fy={},cx={},cy={},"
      "noise={},seed={},color={},color_jitter_ms={}",
      o.scene, trajectory_kind_name(o.trajectory), o.frames, K.width, K.height, K.fx, K.fy, K.cx,
      K.cy, o.noise ? "kinect" : "none", o.seed, o.with_color ? 1 : 0, o.color_jitter_ms);
}

bool operator==(const SyntheticOptions& a, const SyntheticOptions& b) {
  return a.scene == b.scene && a.trajectory == b.trajectory && a.frames == b.frames &&
         a.intrinsics == b.intrinsics && a.noise == b.noise && a.seed == b.seed &&
         a.with_color == b.with_color && a.color_jitter_ms == b.color_jitter_ms;
}

}  // namespace kf::synth
