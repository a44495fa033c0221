#include "knobfusion/server/local_source.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/server/log.hpp"
#include "knobfusion/server/replay_client.hpp"

namespace kf::server {

LocalSource::LocalSource(ServerContext& ctx, std::unique_ptr<Sequence> sequence,
                         const std::string& record_dir)
    : ctx_(ctx), sequence_(std::move(sequence)) {
  if (auto why =
          ctx_.session.acquire_producer(sequence_->intrinsics(), "source " + sequence_->name()))
    throw Error(fmt::format("serve --source {}: {}", sequence_->name(), *why));
  if (!record_dir.empty()) recorder_.emplace(record_dir, sequence_->intrinsics());
  log_event("source {}: feeding the session, camera {}", sequence_->name(),
            sequence_->intrinsics().to_string());
  thread_ = std::thread([this] { feed(); });
}

LocalSource::~LocalSource() {
  join();
}

void LocalSource::join() {
  if (thread_.joinable()) thread_.join();
}

void LocalSource::feed() {
  const Sequence& sequence = *sequence_;
  Stopwatch clock;
  double first_timestamp_s = 0;
  std::size_t fed = 0, load_errors = 0;
  std::string ended = "the sequence ended";
  for (std::size_t i = 0; i < sequence.size() && !ctx_.stopping; ++i) {
    RgbdFrame frame;
    try {
      frame = sequence.load(i);
    } catch (const InputError& e) {  // a bad file: skip it, as run does
      log_event("source: {}", e.what());
      ++load_errors;
      continue;
    } catch (const std::exception& e) {  // a camera that stopped: the session keeps its map
      ended = e.what();
      break;
    }
    if (i == 0) first_timestamp_s = frame.timestamp_s;
    wait_until_due(clock, 0, sequence, 0, i, first_timestamp_s, frame.timestamp_s);
    if (!ctx_.session.claim_timestamp(frame.timestamp_s)) {
      log_event("source: frame {} skipped: timestamp {:.6f} is not after the last one", i,
                frame.timestamp_s);
      continue;
    }
    try {
      if (recorder_) recorder_->record(frame);
    } catch (const std::exception& e) {
      log_event("source: recording stopped: {}", e.what());
      recorder_.reset();
    }
    ctx_.session.submit({std::move(frame), i, Clock::now(), nullptr});
    ++fed;
  }
  if (ctx_.stopping) ended = "the server is stopping";
  ctx_.session.release_producer();
  log_event("source {}: {} frames fed ({} load errors){}; {}", sequence.name(), fed, load_errors,
            recorder_ ? fmt::format(", {} recorded", recorder_->frames()) : "", ended);
}

}  // namespace kf::server
