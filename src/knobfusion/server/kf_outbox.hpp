#pragma once
// The replies of one knobfusion-protocol producer, between the fusion worker (which only
// enqueues) and the connection's writer thread (which encodes and sends). Bounded, and never
// in the way of the producer's frames: beyond kMaxImages waiting images a result goes out
// without its image; beyond kMaxResults waiting results the oldest waiting result is dropped
// (counted) — a producer that does not read its replies goes on being fused.
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "knobfusion/server/kf_protocol.hpp"
#include "knobfusion/server/session.hpp"

namespace kf::server {

class KfOutbox : public FrameSink {
 public:
  static constexpr std::size_t kMaxImages = 4;
  static constexpr std::size_t kMaxResults = 64;

  void deliver(const ProcessedFrame& frame) override;
  // A reply that is never dropped (SAVED, BYE, ERROR: a few per connection).
  void push_raw(Bytes message);
  // No more replies: the writer sends what is queued, then stops.
  void close();

  struct Item {
    std::optional<ProcessedFrame> frame;
    Bytes raw;
  };
  // Next reply; nullopt once closed and empty.
  std::optional<Item> next();
  // Results handed in by the worker, and those of them dropped unsent.
  std::size_t delivered() const;
  std::size_t results_dropped() const;
  std::size_t images_omitted() const;

 private:
  void drop_oldest_result();

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> items_;
  std::size_t results_waiting_ = 0;
  std::size_t images_waiting_ = 0;
  std::size_t delivered_ = 0;
  std::size_t results_dropped_ = 0;
  std::size_t images_omitted_ = 0;
  bool closed_ = false;
};

}  // namespace kf::server
