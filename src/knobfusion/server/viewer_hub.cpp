#include "knobfusion/server/viewer_hub.hpp"

#include "knobfusion/io/image_io.hpp"

namespace kf::server {

const std::string& ViewerFrame::png() const {
  std::call_once(png_once_, [&] {
    // Fastest deflate level: the viewer wants low latency, not small files.
    if (image_ && !image_->empty()) png_ = encode_png_rgba8(*image_, 1);
  });
  return png_;
}

void ViewerHub::publish(nlohmann::json status, std::shared_ptr<const RgbaImage> image,
                        const Eigen::Vector3d& t_W_C) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++seq_;
    trajectory_.push_back({static_cast<float>(t_W_C.x()), static_cast<float>(t_W_C.y()),
                           static_cast<float>(t_W_C.z())});
    status["trajectory_length"] = trajectory_.size();
    latest_ = std::make_shared<const ViewerFrame>(seq_, std::move(status), std::move(image));
  }
  changed_.notify_all();
}

std::shared_ptr<const ViewerFrame> ViewerHub::wait_newer(std::uint64_t after,
                                                         std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool ready = changed_.wait_for(
      lock, timeout, [&] { return stopped_.load() || (latest_ && latest_->seq() > after); });
  if (!ready || stopped_.load()) return nullptr;
  ++served_;
  return latest_;
}

std::shared_ptr<const ViewerFrame> ViewerHub::latest() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::vector<Position> ViewerHub::trajectory_from(std::size_t first) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (first >= trajectory_.size()) return {};
  return {trajectory_.begin() + static_cast<std::ptrdiff_t>(first), trajectory_.end()};
}

bool ViewerHub::add_viewer() {
  int n = viewers_.load();
  while (n < max_viewers_)
    if (viewers_.compare_exchange_weak(n, n + 1)) return true;
  return false;
}

void ViewerHub::remove_viewer() {
  --viewers_;
}

nlohmann::json ViewerHub::stats() const {
  return {{"viewers", viewers_.load()},
          {"max_viewers", max_viewers_},
          {"viewer_frames_sent", served_.load()},
          {"viewer_frames_skipped", skipped_.load()}};
}

void ViewerHub::stop() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  changed_.notify_all();
}

}  // namespace kf::server
