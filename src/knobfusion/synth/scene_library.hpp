#pragma once
// Built-in scenes. All share one room, 4 x 3 x 2.5 m: free space x in [-2, 2], y in [-1.5, 1.5],
// z in [0, 2.5] (z up, floor at z = 0), so the default trajectories (trajectories.hpp) fit all.
//  "room"        the default: a table (yawed 15 deg) carrying a ball, a mug, a ring (torus) and
//                a 5 cm die, a ramp pitched 25 deg on the floor, and along the walls a rounded
//                cabinet, a floor-to-ceiling pillar, a shelf with two books (one leaning), a
//                picture frame and a bench. Features from 4 cm (ring tube, die) to metres.
//  "sphere_room" the room with one 0.4 m sphere at its centre: the simplest analytic target
//                (map error against a known sphere).
//  "wall"        the room with a flat panel on its +y wall (y = 1.5), x in [-1.9, 1.9], z in
//                [0.2, 2.3], in a 5 cm black-and-white checker: with trajectory=slide the camera
//                sees nothing else, geometry that fixes neither the motion along the panel nor
//                the turn about its normal (depth-only tracking is degenerate there).
#include <string>
#include <vector>

#include "knobfusion/synth/scene.hpp"

namespace kf::synth {

std::vector<std::string> scene_names();

// Throws kf::Error listing the known names when `name` is not one of them.
Scene make_scene(const std::string& name);

}  // namespace kf::synth
