// The openni2:// source (OpenNI 2.2, Debian's libopenni2-dev).
#include <OpenNI.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include "knobfusion/camera/openni2_source.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/image_resample.hpp"

namespace kf {
namespace {

constexpr int kWaitMs = 5000;  // a frame later than this: the camera has stopped

// OpenNI's last error as " (...)", or "" when it has none.
std::string openni_error() {
  const char* e = openni::OpenNI::getExtendedError();
  return e != nullptr && *e != '\0' ? fmt::format(" ({})", e) : "";
}

// The mode nearest 640x480 at 30 Hz in the wanted pixel format, or nullptr.
const openni::VideoMode* best_mode(const openni::SensorInfo* info, openni::PixelFormat format) {
  if (info == nullptr) return nullptr;
  const openni::Array<openni::VideoMode>& modes = info->getSupportedVideoModes();
  const openni::VideoMode* best = nullptr;
  int best_cost = std::numeric_limits<int>::max();
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    if (m.getPixelFormat() != format) continue;
    const int cost = std::abs(m.getResolutionX() - 640) + std::abs(m.getResolutionY() - 480) +
                     10 * std::abs(m.getFps() - 30);
    if (cost < best_cost) best = &m, best_cost = cost;
  }
  return best;
}

class Openni2Sequence : public Sequence {
 public:
  Openni2Sequence(const std::string& input, const DatasetOptions& options, std::size_t max_frames)
      : name_(input), options_(options), frames_(max_frames) {
    if (frames_ == 0) frames_ = std::numeric_limits<std::size_t>::max() / 4;  // until stopped
    if (openni::OpenNI::initialize() != openni::STATUS_OK)
      throw Error(fmt::format("{}: OpenNI2 did not start{}", input, openni_error()));
    const std::string uri = input.substr(std::string(kOpenni2Scheme).size());
    if (device_.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK) {
      openni::OpenNI::shutdown();
      throw Error(fmt::format(
          "{}: no OpenNI2 camera could be opened{}; is one connected, and its driver in "
          "OpenNI2's Drivers folder? A recording can be replayed as openni2://FILE.oni",
          input, openni_error()));
    }
    start_stream(depth_, openni::SENSOR_DEPTH, openni::PIXEL_FORMAT_DEPTH_1_MM, "depth");
    if (options.load_color) {
      start_stream(color_, openni::SENSOR_COLOR, openni::PIXEL_FORMAT_RGB888, "colour");
      if (device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
        device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
      device_.setDepthColorSyncEnabled(true);
    }
    const openni::VideoMode mode = depth_.getVideoMode();
    const int w = mode.getResolutionX(), h = mode.getResolutionY();
    PinholeIntrinsics full;
    if (options.camera) {
      full = intrinsics_of(*options.camera, w, h);
      source_ = options.camera->source;
      if (options.camera->depth_scale) metres_per_unit_ = 1.0f / *options.camera->depth_scale;
    } else {  // a pinhole with the stream's field of view, centred
      full = {w,
              h,
              static_cast<float>(w / (2 * std::tan(depth_.getHorizontalFieldOfView() / 2))),
              static_cast<float>(h / (2 * std::tan(depth_.getVerticalFieldOfView() / 2))),
              (w - 1) / 2.0f,
              (h - 1) / 2.0f};
      source_ = "the OpenNI2 depth stream's field of view";
    }
    K_ = options.half_resolution ? full.downsampled(2) : full;
  }

  ~Openni2Sequence() override {
    depth_.stop();
    depth_.destroy();
    if (color_.isValid()) {
      color_.stop();
      color_.destroy();
    }
    device_.close();
    openni::OpenNI::shutdown();
  }

  std::string name() const override { return name_; }
  std::size_t size() const override { return frames_; }
  PinholeIntrinsics intrinsics() const override { return K_; }
  const Trajectory* ground_truth() const override { return nullptr; }
  std::optional<Pose> ground_truth_pose(std::size_t) const override { return std::nullopt; }
  std::string intrinsics_source() const override { return source_; }
  std::optional<double> depth_units_per_metre() const override { return 1.0 / metres_per_unit_; }

  RgbdFrame load(std::size_t index) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (index != next_index_)
      throw Error(fmt::format("{}: a live camera is read in order (frame {} asked, {} next)", name_,
                              index, next_index_));
    ++next_index_;
    openni::VideoStream* streams[] = {&depth_};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, kWaitMs) != openni::STATUS_OK)
      throw Error(fmt::format("{}: no depth frame for {} ms{}", name_, kWaitMs, openni_error()));
    openni::VideoFrameRef depth;
    if (depth_.readFrame(&depth) != openni::STATUS_OK)
      throw Error(fmt::format("{}: reading a depth frame failed{}", name_, openni_error()));
    RgbdFrame frame;
    frame.index = index;
    frame.timestamp_s = static_cast<double>(depth.getTimestamp()) * 1e-6;
    frame.source = fmt::format("{} frame {}", name_, depth.getFrameIndex());
    Depth16Image raw(depth.getWidth(), depth.getHeight());
    const auto* pixels = static_cast<const openni::DepthPixel*>(depth.getData());
    const int stride = depth.getStrideInBytes() / static_cast<int>(sizeof(openni::DepthPixel));
    for (int y = 0; y < raw.height(); ++y)
      std::copy(pixels + y * stride, pixels + y * stride + raw.width(), &raw.at(0, y));
    frame.depth_m = depth_from_raw(raw, metres_per_unit_);
    if (color_.isValid()) frame.color = read_color();
    if (options_.half_resolution) {
      frame.depth_m = downscale_depth_2x(frame.depth_m, options_.downscale);
      if (frame.color) frame.color = downscale_color_2x(*frame.color);
    }
    return frame;
  }

 private:
  void start_stream(openni::VideoStream& stream, openni::SensorType sensor,
                    openni::PixelFormat format, const char* what) {
    if (stream.create(device_, sensor) != openni::STATUS_OK)
      throw Error(fmt::format("{}: the camera has no {} stream{}", name_, what, openni_error()));
    if (const openni::VideoMode* mode = best_mode(device_.getSensorInfo(sensor), format))
      stream.setVideoMode(*mode);
    if (stream.start() != openni::STATUS_OK)
      throw Error(fmt::format("{}: the {} stream did not start{}", name_, what, openni_error()));
  }

  ColorImage read_color() const {
    openni::VideoFrameRef c;
    if (color_.readFrame(&c) != openni::STATUS_OK)
      throw Error(fmt::format("{}: reading a colour frame failed{}", name_, openni_error()));
    ColorImage image(c.getWidth(), c.getHeight());
    const auto* rows = static_cast<const std::uint8_t*>(c.getData());
    for (int y = 0; y < image.height(); ++y)
      std::memcpy(&image.at(0, y), rows + y * c.getStrideInBytes(),
                  static_cast<std::size_t>(image.width()) * 3);
    return image;
  }

  std::string name_;
  DatasetOptions options_;
  std::size_t frames_;
  std::string source_;
  float metres_per_unit_ = 1.0f / 1000.0f;  // PIXEL_FORMAT_DEPTH_1_MM
  PinholeIntrinsics K_;
  mutable openni::Device device_;
  mutable openni::VideoStream depth_, color_;
  mutable std::mutex mutex_;
  mutable std::size_t next_index_ = 0;
};

}  // namespace

std::unique_ptr<Sequence> open_openni2(const std::string& input, const DatasetOptions& options,
                                       std::size_t max_frames) {
  return std::make_unique<Openni2Sequence>(input, options, max_frames);
}

}  // namespace kf
