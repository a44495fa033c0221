#include "knobfusion/server/kf_outbox.hpp"

#include <algorithm>

namespace kf::server {

void KfOutbox::drop_oldest_result() {
  const auto oldest =
      std::find_if(items_.begin(), items_.end(), [](const Item& i) { return i.frame.has_value(); });
  if (oldest == items_.end()) return;
  if (oldest->frame->image) --images_waiting_;
  items_.erase(oldest);
  --results_waiting_;
  ++results_dropped_;
}

void KfOutbox::deliver(const ProcessedFrame& frame) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++delivered_;
    if (results_waiting_ >= kMaxResults) drop_oldest_result();
    Item item{frame, {}};
    if (item.frame->image && images_waiting_ >= kMaxImages) {
      item.frame->image.reset();
      ++images_omitted_;
    }
    if (item.frame->image) ++images_waiting_;
    ++results_waiting_;
    items_.push_back(std::move(item));
  }
  changed_.notify_all();
}

void KfOutbox::push_raw(Bytes message) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    items_.push_back(Item{std::nullopt, std::move(message)});
  }
  changed_.notify_all();
}

void KfOutbox::close() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

std::optional<KfOutbox::Item> KfOutbox::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return closed_ || !items_.empty(); });
  if (items_.empty()) return std::nullopt;
  Item item = std::move(items_.front());
  items_.pop_front();
  if (item.frame) {
    --results_waiting_;
    if (item.frame->image) --images_waiting_;
  }
  return item;
}

std::size_t KfOutbox::delivered() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return delivered_;
}
std::size_t KfOutbox::results_dropped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return results_dropped_;
}
std::size_t KfOutbox::images_omitted() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return images_omitted_;
}

}  // namespace kf::server
