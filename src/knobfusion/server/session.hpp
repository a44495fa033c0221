#pragma once
// One mapping session: one Pipeline (built from the first producer's camera), one producer at a
// time, a fusion worker fed through a bounded drop-oldest queue, and the run's outputs
// (trajectory, mesh, render, report) written when the session ends.
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "knobfusion/pipeline/backend_factory.hpp"
#include "knobfusion/pipeline/pipeline.hpp"
#include "knobfusion/pipeline/run_outputs.hpp"
#include "knobfusion/pipeline/sequence_runner.hpp"
#include "knobfusion/server/bounded_queue.hpp"
#include "knobfusion/server/viewer_hub.hpp"

namespace kf::server {

using Clock = std::chrono::steady_clock;

struct SessionOptions {
  PipelineConfig config;
  std::size_t queue_capacity = 2;
  std::string out_dir = "out/serve";
  OutputOptions outputs;
  std::string save_map_path;         // written on finish() and on save requests; empty: never
  std::string load_map_path;         // the map the session starts from; empty: an empty map
  std::optional<Pose> initial_pose;  // with load_map_path; else the map's last pose
};

// A map written by Session::save_map.
struct SavedMap {
  std::string path;
  std::uintmax_t file_bytes = 0;
  std::uint64_t frames = 0;  // frames fused into the map, those of a loaded map included
};

// What the worker hands back for each submitted frame (processed or dropped).
struct ProcessedFrame {
  std::uint64_t sequence = 0;
  bool dropped = false;  // pushed out of the full queue, never processed
  FrameResult result;
  std::shared_ptr<const RgbaImage> image;  // the model shaded from the frame's pose
  double process_ms = 0;
  double queue_ms = 0;
};

// Receives results on the worker thread; implementations must return quickly (no socket I/O).
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void deliver(const ProcessedFrame& frame) = 0;
};

struct QueuedFrame {
  RgbdFrame frame;
  std::uint64_t sequence = 0;
  Clock::time_point received;
  std::shared_ptr<FrameSink> sink;
};

class Session {
 public:
  Session(SessionOptions options, ViewerHub& hub);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Claims the producer slot for a stream with camera K. Returns why not when another producer
  // holds it or K differs from the session's camera.
  std::optional<std::string> acquire_producer(const PinholeIntrinsics& K, const std::string& who);
  void release_producer();
  // Who holds the producer slot ("kf 127.0.0.1:5000", "tablet ..."), empty when free.
  std::string producer();

  // Frame timestamps increase strictly over the whole session (one trajectory): claims `t`,
  // or returns false when it is not after the last claimed one.
  bool claim_timestamp(double timestamp_s);
  std::size_t frames_submitted() const { return submitted_.load(); }
  // Never blocks: a full queue drops its oldest frame (answered through its sink as dropped).
  void submit(QueuedFrame frame);
  // Waits until every submitted frame has been processed or dropped.
  void drain();
  // Writes the map to options().save_map_path after the frames submitted so far are processed
  // (the caller waits for them). Throws kf::Error when there is no map yet, no path, or the
  // write fails (the previous file under that name is then intact).
  SavedMap save_map();
  // Stops the worker after draining and writes the outputs and the map (idempotent). Returns
  // the folder.
  std::string finish(const nlohmann::json& server_stats);

  std::size_t frames_processed() const { return processed_.load(); }
  std::size_t frames_dropped() const { return dropped_.load(); }
  const SessionOptions& options() const { return options_; }

 private:
  void worker_loop();
  void process(QueuedFrame& item);
  SavedMap save_map_locked();
  nlohmann::json viewer_status(const ProcessedFrame& done, const std::string& status);

  SessionOptions options_;
  DeviceRegistry devices_;  // the OpenCL devices of the session's backends
  ViewerHub& hub_;
  BoundedQueue<QueuedFrame> queue_;
  std::mutex pipeline_mutex_;           // the worker's frames against save_map()
  std::unique_ptr<Pipeline> pipeline_;  // built by the first producer
  PinholeIntrinsics K_;
  std::mutex producer_mutex_;
  std::string producer_;  // who holds the slot, empty when free
  std::optional<double> last_timestamp_s_;
  std::atomic<std::size_t> submitted_{0}, processed_{0}, dropped_{0}, answered_{0};
  std::atomic<bool> stop_worker_{false};
  std::thread worker_;
  RunSummary summary_;  // worker thread only until finish()
  Clock::time_point started_ = Clock::now();
  std::vector<double> recent_done_s_;  // completion times of the last frames, for fps
  long dropped_blocks_total_ = 0;
  bool finished_ = false;
};

}  // namespace kf::server
