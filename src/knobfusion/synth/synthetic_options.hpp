#pragma once
// What a synthetic sequence renders, and its one-string form (the CLI's --input synthetic:...).
//
// Spec grammar: "synthetic" [":" item ("," item)*], item = key "=" value | bare word.
//   scene=room|sphere_room|wall   trajectory=handheld|orbit|slide   frames=N (1..1000000)
//   width=W height=H (1..8192; intrinsics are the default's, rescaled, unless given)
//   fx= fy= cx= cy= (pixels)      noise=kinect|none             seed=N (unsigned 64-bit)
//   color=1|0 (also true/false, on/off, yes/no)
//   color_jitter_ms=J (-100..100): even frames' colour rendered J ms after their depth, odd
//   frames' J ms before, each stamped with its own instant (a free-running colour stream
//   whose frames fall on either side of the depth's, as a Kinect v1's do; 0: the same instant)
// A bare word names a trajectory ("synthetic:orbit") or a scene ("synthetic:sphere_room").
// Every key may appear once. "synthetic" alone is the system's default input: the hand-held
// path through "room", 300 frames, 320 x 240, Kinect noise, colour, seed 1.
#include <cstddef>
#include <cstdint>
#include <string>

#include "knobfusion/core/camera.hpp"

namespace kf::synth {

enum class TrajectoryKind { kHandheld, kOrbit, kSlide };

// Half-resolution Kinect v1: 320 x 240, fx = fy = 262.5, cx = 159.5, cy = 119.5 (the usual
// full-resolution 525 / 319.5 / 239.5 halved, pixel centres at integers).
PinholeIntrinsics default_synthetic_intrinsics();

struct SyntheticOptions {
  std::string scene = "room";
  TrajectoryKind trajectory = TrajectoryKind::kHandheld;
  std::size_t frames = 300;
  PinholeIntrinsics intrinsics = default_synthetic_intrinsics();
  bool noise = true;       // the Kinect model of kinect_noise.hpp with its defaults
  std::uint64_t seed = 1;  // hand-held path and noise (orbit and slide are fixed)
  bool with_color = true;
  double color_jitter_ms = 0;
};

// Throws kf::Error naming the spec and the offending item: wrong prefix, unknown key or word,
// empty or repeated item, malformed or out-of-range value.
SyntheticOptions parse_synthetic_spec(const std::string& spec);

// The canonical spec (every key, fixed order); parse_synthetic_spec(to_spec(o)) == o.
std::string to_spec(const SyntheticOptions& options);

std::string trajectory_kind_name(TrajectoryKind kind);

bool operator==(const SyntheticOptions& a, const SyntheticOptions& b);

}  // namespace kf::synth
