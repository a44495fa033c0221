#include "knobfusion/server/session.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "knobfusion/core/error.hpp"
#include "knobfusion/pipeline/fed_frames.hpp"
#include "knobfusion/pipeline/render.hpp"
#include "knobfusion/pipeline/run_report.hpp"
#include "knobfusion/server/log.hpp"

namespace kf::server {
namespace {

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

const char* frame_status(const FrameResult& r) {
  return r.fused ? "fused" : !r.tracking.failure.empty() ? "tracking_failed" : "skipped";
}

}  // namespace

Session::Session(SessionOptions options, ViewerHub& hub)
    : options_(std::move(options)), hub_(hub), queue_(options_.queue_capacity) {
  worker_ = std::thread([this] { worker_loop(); });
}

Session::~Session() {
  stop_worker_ = true;
  if (worker_.joinable()) worker_.join();
}

std::optional<std::string> Session::acquire_producer(const PinholeIntrinsics& K,
                                                     const std::string& who) {
  const std::lock_guard<std::mutex> lock(producer_mutex_);
  if (finished_) return "the session is shutting down";
  if (!producer_.empty()) return fmt::format("the session already has a producer ({})", producer_);
  if (pipeline_ && !(K == K_))
    return fmt::format("camera {} differs from the session's camera {}", K.to_string(),
                       K_.to_string());
  if (!pipeline_) {
    try {
      pipeline_ = std::make_unique<Pipeline>(
          options_.config, K, make_map_backend(options_.config, devices_, K.width, K.height),
          make_icp_backend(options_.config, devices_, K.width, K.height));
      if (!options_.load_map_path.empty()) {
        const MapFileState loaded =
            pipeline_->load_map(options_.load_map_path, options_.initial_pose);
        log_event("session: map {} loaded ({} blocks, saved after {} frames)",
                  options_.load_map_path, pipeline_->map_backend().map().allocated_blocks(),
                  loaded.frames);
      }
    } catch (const std::exception& e) {
      pipeline_.reset();
      return fmt::format("cannot start the map: {}", e.what());
    }
    K_ = K;
    log_event("session: map started for camera {}", K.to_string());
  }
  producer_ = who;
  return std::nullopt;
}

void Session::release_producer() {
  const std::lock_guard<std::mutex> lock(producer_mutex_);
  producer_.clear();
}

std::string Session::producer() {
  const std::lock_guard<std::mutex> lock(producer_mutex_);
  return producer_;
}

bool Session::claim_timestamp(double timestamp_s) {
  const std::lock_guard<std::mutex> lock(producer_mutex_);
  if (last_timestamp_s_ && !(timestamp_s > *last_timestamp_s_)) return false;
  last_timestamp_s_ = timestamp_s;
  return true;
}

void Session::submit(QueuedFrame frame) {
  ++submitted_;
  std::optional<QueuedFrame> displaced = queue_.push(std::move(frame));
  if (!displaced) return;
  ++dropped_;
  ProcessedFrame dropped;
  dropped.sequence = displaced->sequence;
  dropped.dropped = true;
  dropped.queue_ms = ms_between(displaced->received, Clock::now());
  if (displaced->sink) displaced->sink->deliver(dropped);
  ++answered_;
}

void Session::drain() {
  while (answered_.load() < submitted_.load())
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

void Session::worker_loop() {
  while (!stop_worker_.load()) {
    std::optional<QueuedFrame> item = queue_.pop(std::chrono::milliseconds(50));
    if (!item) continue;
    try {
      process(*item);
    } catch (const std::exception& e) {  // a backend failure must not kill the server silently
      log_event("session: frame {} failed: {}", item->sequence, e.what());
      ProcessedFrame failed;
      failed.sequence = item->sequence;
      failed.result.skipped_reason = e.what();
      if (item->sink) item->sink->deliver(failed);
    }
    ++answered_;
  }
}

void Session::process(QueuedFrame& item) {
  const std::lock_guard<std::mutex> lock(pipeline_mutex_);
  ProcessedFrame done;
  done.sequence = item.sequence;
  const Clock::time_point start = Clock::now();
  done.queue_ms = ms_between(item.received, start);
  done.result = pipeline_->process(item.frame, std::nullopt);
  if (pipeline_->has_model())
    done.image = std::make_shared<const RgbaImage>(render_shaded(pipeline_->last_raycast()));
  done.process_ms = ms_between(start, Clock::now());
  ++processed_;

  FrameLog log;
  log.index = item.frame.index;
  log.timestamp_s = item.frame.timestamp_s;
  log.result = done.result;
  log.frame_ms = done.process_ms;
  record_frame(summary_, std::move(log));
  dropped_blocks_total_ += done.result.allocation.dropped_blocks;

  if (item.sink) item.sink->deliver(done);
  hub_.publish(viewer_status(done, frame_status(done.result)), done.image,
               done.result.T_W_C.translation());
}

nlohmann::json Session::viewer_status(const ProcessedFrame& done, const std::string& status) {
  const double now_s = std::chrono::duration<double>(Clock::now() - started_).count();
  recent_done_s_.push_back(now_s);
  if (recent_done_s_.size() > 30) recent_done_s_.erase(recent_done_s_.begin());
  const double span_s = recent_done_s_.back() - recent_done_s_.front();
  const double fps = span_s > 0 ? (recent_done_s_.size() - 1) / span_s : 0.0;

  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, samples] : pipeline_->timings().samples())
    if (!samples.empty()) stages[stage] = samples.back();
  const FrameResult& r = done.result;
  const Eigen::Vector3d t = r.T_W_C.translation();
  const Eigen::Quaterniond q(r.T_W_C.rotation());
  const TsdfMap& map = pipeline_->map_backend().map();
  return {{"frame", done.sequence},
          {"frames_processed", processed_.load()},
          {"frames_dropped", dropped_.load()},
          {"timestamp_s", r.timestamp_s},
          {"status", status},
          {"tracked", r.tracked},
          {"skipped_reason", r.skipped_reason},
          {"tracking",
           {{"inlier_ratio", r.tracking.inlier_ratio},
            {"residual_rms_m", r.tracking.residual_rms_m},
            {"iterations", r.tracking.iterations}}},
          {"pose", {{"t", {t.x(), t.y(), t.z()}}, {"q", {q.x(), q.y(), q.z(), q.w()}}}},
          {"stage_ms", stages},
          {"process_ms", done.process_ms},
          {"queue_ms", done.queue_ms},
          {"fps", fps},
          {"dropped_blocks_frame", r.allocation.dropped_blocks},
          {"dropped_blocks_total", dropped_blocks_total_},
          {"allocated_blocks", map.allocated_blocks()},
          {"pool_blocks", map.config().num_blocks}};
}

SavedMap Session::save_map() {
  const std::lock_guard<std::mutex> lock(pipeline_mutex_);
  return save_map_locked();
}

SavedMap Session::save_map_locked() {
  if (options_.save_map_path.empty()) throw Error("the server was started without a map file");
  if (!pipeline_) throw Error("no map yet: no producer has connected");
  const std::filesystem::path folder = std::filesystem::path(options_.save_map_path).parent_path();
  if (!folder.empty()) prepare_output_dir(folder.string());
  pipeline_->save_map(options_.save_map_path);
  SavedMap saved{options_.save_map_path, std::filesystem::file_size(options_.save_map_path),
                 pipeline_->frames_processed()};
  log_event("session: map saved to {} ({} bytes, {} frames)", saved.path, saved.file_bytes,
            saved.frames);
  return saved;
}

std::string Session::finish(const nlohmann::json& server_stats) {
  {
    const std::lock_guard<std::mutex> lock(producer_mutex_);
    if (finished_) return options_.out_dir;
    finished_ = true;
  }
  drain();
  stop_worker_ = true;
  if (worker_.joinable()) worker_.join();
  summary_.wall_s = std::chrono::duration<double>(Clock::now() - started_).count();

  prepare_output_dir(options_.out_dir);
  nlohmann::json server = server_stats;
  server["frames_received"] = submitted_.load();
  server["frames_processed"] = processed_.load();
  server["frames_dropped_queue_full"] = dropped_.load();
  if (!pipeline_) {
    nlohmann::json report = {{"input", "stream"},
                             {"server", server},
                             {"note", "no producer connected: no map, no trajectory"}};
    std::ofstream(options_.out_dir + "/report.json") << report.dump(2) << '\n';
    return options_.out_dir;
  }
  const FedFrames sequence("stream", K_, summary_.frames);
  RunDescription what{"stream", describe_backends(options_.config, devices_)};
  nlohmann::json report = make_run_report(what, sequence, *pipeline_, summary_);
  if (!options_.save_map_path.empty()) {
    try {
      const SavedMap saved = save_map_locked();
      report["map_file"] = {
          {"path", saved.path}, {"bytes", saved.file_bytes}, {"frames", saved.frames}};
    } catch (const std::exception& e) {  // the other outputs are still written
      log_event("session: the map was not saved: {}", e.what());
      report["map_file"] = {{"path", options_.save_map_path}, {"error", e.what()}};
    }
  }
  report["server"] = server;
  write_run_outputs(options_.out_dir, *pipeline_, nullptr, report, &summary_, options_.outputs);
  return options_.out_dir;
}

}  // namespace kf::server
