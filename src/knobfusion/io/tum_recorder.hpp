#pragma once
// Records frames as a TUM-layout folder, so that a live session replays like any dataset:
// depth/<t>.png (16-bit, 5000 units per metre as TUM), rgb/<t>.png, depth.txt and rgb.txt,
// and camera.json with the frames' own intrinsics and depth scale. The frames are recorded as
// given (after any halving), so replay them with --full-resolution. The lists are flushed after
// every frame: a session that dies keeps what it recorded.
#include <cstdio>
#include <memory>
#include <string>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/frame.hpp"

namespace kf {

// A TUM list's timestamp of a frame's colour ("%.6f" s, the list's and the file name's): the
// colour's own capture time where it has one, else its depth's.
std::string tum_color_stamp(const RgbdFrame& frame);

class TumRecorder {
 public:
  // Creates `folder` (which must not hold a recording already: depth.txt) and its camera.json.
  // Throws kf::Error naming the folder.
  TumRecorder(const std::string& folder, const PinholeIntrinsics& K);
  ~TumRecorder();
  TumRecorder(const TumRecorder&) = delete;
  TumRecorder& operator=(const TumRecorder&) = delete;

  // Throws InputError naming the file when a write fails, or kf::Error for a frame of another
  // size than K.
  void record(const RgbdFrame& frame);
  std::size_t frames() const { return frames_; }

 private:
  std::string folder_;
  PinholeIntrinsics K_;
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, FileCloser> depth_list_, rgb_list_;
  std::size_t frames_ = 0;
};

}  // namespace kf
