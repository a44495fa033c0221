// The replay client over the paper's tablet protocol: each frame's depth becomes camera-frame
// points; the server answers uint64 1 and sends the image to this client's UDP port.
#include <fmt/format.h>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/pipeline/progress.hpp"
#include "knobfusion/server/replay_client.hpp"
#include "knobfusion/server/tablet_protocol.hpp"

namespace kf::server {
namespace {

using namespace tablet;

const std::atomic<bool> kNeverStop{false};

// Collects images from UDP on a background thread; remembers when each frame completed.
class ImageReceiver {
 public:
  ImageReceiver(std::uint16_t port, const Stopwatch& clock)
      : udp_(bind_udp("0.0.0.0", port)), clock_(clock), thread_([this] { run(); }) {}
  ~ImageReceiver() {
    stop_ = true;
    thread_.join();
  }
  // Completion time (clock ms) of frame's image, waiting up to timeout_ms; < 0 when none.
  double wait_for(std::uint32_t frame, int timeout_ms) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                      [&] { return done_ms_.count(frame) > 0; });
    const auto it = done_ms_.find(frame);
    return it == done_ms_.end() ? -1 : it->second;
  }

 private:
  void run() {
    const std::size_t image_bytes =
        static_cast<std::size_t>(kTabletIntrinsics.width) * kTabletIntrinsics.height * 4;
    ImageAssembler assembler(image_bytes);
    while (!stop_) {
      const Bytes d = receive_datagram(udp_, 50);
      if (d.empty()) continue;
      Parsed<Datagram> datagram = parse_datagram(d, image_bytes);
      if (!datagram || !assembler.add(datagram.value())) continue;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        done_ms_[assembler.frame()] = clock_.elapsed_ms();
      }
      changed_.notify_all();
    }
  }

  Socket udp_;
  const Stopwatch& clock_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::uint32_t, double> done_ms_;
  std::thread thread_;
};

void write_folder_intrinsics(const std::string& dir) {
  std::filesystem::create_directories(dir);
  const PinholeIntrinsics& K = kTabletIntrinsics;
  const nlohmann::json j = {{"width", K.width},
                            {"height", K.height},
                            {"fx", K.fx},
                            {"fy", K.fy},
                            {"cx", K.cx},
                            {"cy", K.cy},
                            {"depth_scale", 1.0 / kMetresPerUnit},
                            {"frame_rate", 30}};
  std::ofstream(dir + "/intrinsics.json") << j.dump(2) << '\n';
}

}  // namespace

ReplaySummary replay_tablet(const Sequence& sequence, const ReplayOptions& o) {
  const PinholeIntrinsics K = sequence.intrinsics();
  const std::size_t first = std::min(o.first, sequence.size());
  const std::size_t end =
      o.frames == 0 ? sequence.size() : std::min(sequence.size(), first + o.frames);
  Stopwatch clock;
  std::unique_ptr<ImageReceiver> images;
  if (o.udp_port != 0) images = std::make_unique<ImageReceiver>(o.udp_port, clock);
  if (!o.depth_folder.empty()) write_folder_intrinsics(o.depth_folder);
  Socket s = connect_tcp(o.to.host, o.to.port);

  ReplaySummary summary;
  ProgressBar progress(end - first, o.progress);
  double first_timestamp_s = 0, base_ms = -1;
  std::uint32_t counter = 0;  // the server numbers the frames it receives from 0
  try {
    for (std::size_t i = first; i < end; ++i) {
      FrameRecord rec;
      rec.index = i;
      RgbdFrame frame;
      try {
        frame = sequence.load(i);
      } catch (const Error& e) {
        rec.status = "load_error";
        summary.frames.push_back(rec);
        continue;
      }
      rec.timestamp_s = frame.timestamp_s;
      if (o.on_loaded) o.on_loaded(frame);
      rec.sequence = counter;
      const std::vector<Point3f> points = backproject(frame.depth_m, K);
      if (!o.depth_folder.empty())
        write_png_gray16(fmt::format("{}/{:06d}.png", o.depth_folder, counter),
                         project_to_depth_mm(points, kTabletIntrinsics));
      const Bytes message = encode_points(points);
      if (i == first) first_timestamp_s = frame.timestamp_s;
      if (base_ms < 0) base_ms = clock.elapsed_ms();
      if (o.real_rate)
        wait_until_due(clock, base_ms, sequence, first, i, first_timestamp_s, frame.timestamp_s);
      const double sent_ms = clock.elapsed_ms();
      rec.sent_s = sent_ms / 1000;
      IoStatus st = write_all(s, message, 30.0);
      if (st != IoStatus::kOk)
        throw Error(fmt::format("stream: sending points: {}", to_string(st)));
      std::uint8_t ack_bytes[kCountBytes];
      st = read_exact(s, ack_bytes, kCountBytes, kNeverStop, o.result_timeout_s);
      if (st != IoStatus::kOk)
        throw Error(fmt::format("stream: waiting for the acknowledgement of frame {}: {}", i,
                                to_string(st)));
      std::uint64_t ack = 0;
      ByteReader(ByteSpan(ack_bytes, kCountBytes)).u64(ack);
      if (ack != kAck) throw Error(fmt::format("stream: acknowledgement {} instead of 1", ack));
      double done_ms = clock.elapsed_ms();
      rec.status = "acked";
      if (images) {
        // The server sends the image before the ack; allow the last datagrams a moment.
        const double image_ms = images->wait_for(counter, 200);
        if (image_ms >= 0) {
          done_ms = std::max(done_ms, image_ms);
          rec.status = "image";
          rec.image_bytes =
              static_cast<std::size_t>(kTabletIntrinsics.width) * kTabletIntrinsics.height * 4;
          ++summary.images;
        }
      }
      rec.latency_ms = done_ms - sent_ms;
      ++summary.results;
      summary.frames.push_back(rec);
      ++counter;
      progress.update(i - first + 1);
    }
  } catch (const Error& e) {
    summary.error = e.what();
  }
  progress.finish();
  summary.wall_s = clock.elapsed_ms() / 1000;
  finish_summary(summary);
  return summary;
}

}  // namespace kf::server
