#include "knobfusion/synth/scene_library.hpp"

#include <cmath>
#include <numbers>

#include "knobfusion/core/error.hpp"

namespace kf::synth {

namespace {

using Eigen::Vector3d;

Pose placed(double x, double y, double z, double yaw_deg = 0, double pitch_deg = 0) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * kDeg, Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * kDeg, Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Vector3d(x, y, z);
  return T;
}

Material solid(Rgb8 c) {
  return {c, c, Pattern::kSolid, 1.0};
}
Material checker(Rgb8 a, Rgb8 b, double period_m) {
  return {a, b, Pattern::kChecker, period_m};
}
Material stripes(Rgb8 a, Rgb8 b, double period_m) {
  return {a, b, Pattern::kStripes, period_m};
}

void add_room(Scene& scene) {
  scene.set_room(Vector3d(-2.0, -1.5, 0.0), Vector3d(2.0, 1.5, 2.5),
                 checker({205, 200, 188}, {150, 146, 136}, 0.5));
}

Scene make_room() {
  Scene scene("room");
  add_room(scene);
  // The table and what stands on it, placed in the table's frame (yawed 15 deg about z).
  const Pose T_W_table = placed(0, 0, 0, 15);
  auto on_table = [&](double x, double y, double z, double yaw_deg = 0) {
    return T_W_table * placed(x, y, z, yaw_deg);
  };
  scene.add(Primitive("table", Box{{0.35, 0.25, 0.25}}, on_table(0, 0, 0.25),
                      stripes({140, 90, 50}, {105, 68, 38}, 0.05)));
  scene.add(Primitive("ball", Sphere{0.10}, on_table(0.17, -0.10, 0.60),
                      checker({200, 40, 40}, {240, 220, 60}, 0.05)));
  scene.add(
      Primitive("mug", Cylinder{0.04, 0.06}, on_table(-0.20, 0.12, 0.56), solid({40, 80, 200})));
  scene.add(
      Primitive("ring", Torus{0.08, 0.02}, on_table(-0.15, -0.10, 0.52), solid({60, 180, 80})));
  scene.add(Primitive("die", Box{{0.025, 0.025, 0.025}}, on_table(0.15, 0.14, 0.525, 30),
                      checker({235, 235, 235}, {30, 30, 30}, 0.02)));
  // A plank pitched 25 deg, its lower edge sunk into the floor (the union is still a solid).
  scene.add(Primitive("ramp", Box{{0.15, 0.10, 0.02}}, placed(0.42, -0.22, 0.06, -20, 25),
                      solid({230, 130, 30})));
  // Along the walls.
  scene.add(Primitive("cabinet", RoundedBox{{0.20, 0.45, 0.50}, 0.04}, placed(1.80, 0.50, 0.50),
                      stripes({90, 120, 150}, {68, 94, 120}, 0.10)));
  scene.add(Primitive("pillar", Cylinder{0.15, 1.25}, placed(-1.70, -1.20, 1.25),
                      stripes({235, 235, 230}, {170, 170, 165}, 0.20)));
  scene.add(
      Primitive("shelf", Box{{0.45, 0.12, 0.02}}, placed(-0.70, 1.38, 1.10), solid({120, 80, 45})));
  scene.add(
      Primitive("book", Box{{0.03, 0.10, 0.11}}, placed(-0.95, 1.38, 1.23), solid({170, 30, 60})));
  scene.add(Primitive("leaning_book", Box{{0.025, 0.09, 0.10}}, placed(-0.86, 1.38, 1.21, 0, 12),
                      solid({30, 120, 110})));
  scene.add(Primitive("frame", RoundedBox{{0.35, 0.015, 0.25}, 0.01}, placed(0.50, -1.485, 1.40),
                      checker({60, 90, 200}, {230, 200, 80}, 0.10)));
  scene.add(Primitive("bench", Box{{0.20, 0.50, 0.20}}, placed(-1.80, 0.40, 0.20),
                      checker({100, 60, 110}, {180, 150, 190}, 0.15)));
  return scene;
}

Scene make_sphere_room() {
  Scene scene("sphere_room");
  add_room(scene);
  scene.add(Primitive("sphere", Sphere{0.40}, placed(0, 0, 0.60),
                      checker({200, 40, 40}, {240, 220, 60}, 0.10)));
  return scene;
}

Scene make_wall() {
  Scene scene("wall");
  add_room(scene);
  // 1 cm thick, its face 5 mm in front of the wall: the whole view is this one plane.
  scene.add(Primitive("panel", Box{{1.9, 0.005, 1.05}}, placed(0, 1.495, 1.25),
                      checker({235, 235, 235}, {25, 25, 25}, 0.05)));
  return scene;
}

}  // namespace

std::vector<std::string> scene_names() {
  return {"room", "sphere_room", "wall"};
}

Scene make_scene(const std::string& name) {
  if (name == "room") return make_room();
  if (name == "sphere_room") return make_sphere_room();
  if (name == "wall") return make_wall();
  std::string known;
  for (const auto& n : scene_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown synthetic scene '" + name + "' (known: " + known + ")");
}

}  // namespace kf::synth
