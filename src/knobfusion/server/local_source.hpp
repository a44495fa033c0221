#pragma once
// `serve --source INPUT`: a producer inside the server process. It holds the session's
// producer slot and feeds it the frames of a live camera (openni2://) or a recorded sequence
// at the sequence's own rate, optionally recording them (--record), until the sequence ends or
// the server stops. Frames go through the same drop-oldest queue as a network producer's.
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/tum_recorder.hpp"
#include "knobfusion/server/server_context.hpp"

namespace kf::server {

class LocalSource {
 public:
  // Claims the producer slot (throws kf::Error when the session refuses the camera) and starts
  // feeding. `record_dir` empty: no recording.
  LocalSource(ServerContext& ctx, std::unique_ptr<Sequence> sequence,
              const std::string& record_dir);
  ~LocalSource();
  LocalSource(const LocalSource&) = delete;
  LocalSource& operator=(const LocalSource&) = delete;

  // Waits for the feeding thread (it ends on its own once ctx.stopping is set).
  void join();

 private:
  void feed();

  ServerContext& ctx_;
  std::unique_ptr<Sequence> sequence_;
  std::optional<TumRecorder> recorder_;
  std::thread thread_;
};

}  // namespace kf::server
