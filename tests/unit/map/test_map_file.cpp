// Map files: a round trip is bit-exact; truncated, foreign, newer, corrupt and mismatched
// files are refused by name with nothing half-loaded; writes replace the file atomically.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "knobfusion/core/error.hpp"
#include "knobfusion/map/map_file.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

MapConfig small_config(bool color) {
  MapConfig c;
  c.num_buckets = 256;
  c.excess_size = 32;
  c.num_blocks = 200;
  c.with_color = color;
  return c;
}

// Blocks in colliding buckets (excess chains), voxels and colours of random values.
void fill(TsdfMap& map, unsigned seed) {
  std::mt19937 rng(seed);
  for (int i = 0; i < 150; ++i) {
    int slot = -1;
    const Eigen::Vector3i b(i % 7, i / 7 - 10, (i * 31) % 13);
    ASSERT_NE(map.find_or_insert(b, &slot), InsertResult::kPoolFull);
    kf_voxel* v = map.block(map.entries()[slot].ptr);
    for (int k = 0; k < KF_BLOCK_VOXELS; ++k) {
      v[k].sdf = static_cast<short>(rng() % 65535 - 32767);
      v[k].w = static_cast<kf_uchar>(rng() % 101);
    }
    if (map.colors() != nullptr)
      for (int k = 0; k < KF_BLOCK_VOXELS; ++k)
        map.colors()[static_cast<std::size_t>(map.entries()[slot].ptr) * KF_BLOCK_VOXELS + k] = {
            static_cast<kf_uchar>(rng()), static_cast<kf_uchar>(rng()),
            static_cast<kf_uchar>(rng()), static_cast<kf_uchar>(rng())};
  }
}

bool same_maps(const TsdfMap& a, const TsdfMap& b) {
  if (a.allocated_blocks() != b.allocated_blocks() ||
      a.used_excess_entries() != b.used_excess_entries() || a.entry_count() != b.entry_count())
    return false;
  const std::size_t n = static_cast<std::size_t>(a.allocated_blocks()) * KF_BLOCK_VOXELS;
  bool same = std::memcmp(a.entries(), b.entries(), sizeof(kf_hash_entry) * a.entry_count()) == 0 &&
              std::memcmp(a.voxels(), b.voxels(), sizeof(kf_voxel) * n) == 0;
  if (a.colors() != nullptr)
    same = same && std::memcmp(a.colors(), b.colors(), sizeof(kf_voxel_rgb) * n) == 0;
  return same;
}

class MapFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("kf_map_file_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
}

std::string load_error(const std::string& path, TsdfMap& map) {
  try {
    load_map(path, map);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(MapFile, RoundTripIsBitExactWithAndWithoutColour) {
  for (bool color : {false, true}) {
    TsdfMap saved(small_config(color));
    fill(saved, 7);
    MapFileState state;
    state.T_W_C.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
    state.T_W_C.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
    state.timestamp_s = 1305031102.175304;
    state.frames = 400;
    state.visible_slots = saved.allocated_slots();
    state.visible_slots.resize(40);
    save_map(path("m.kfmap"), saved, state);
    TsdfMap loaded(small_config(color));
    const MapFileState got = load_map(path("m.kfmap"), loaded);
    EXPECT_TRUE(same_maps(saved, loaded)) << "color " << color;
    EXPECT_EQ(got.T_W_C.matrix(), state.T_W_C.matrix());
    EXPECT_EQ(got.timestamp_s, state.timestamp_s);
    EXPECT_EQ(got.frames, 400u);
    EXPECT_EQ(got.visible_slots, state.visible_slots);
    EXPECT_TRUE(loaded.take_changes().reset);  // device mirrors re-upload everything
    const Eigen::Vector3i b(3, -10, (3 * 31) % 13);
    EXPECT_EQ(loaded.find_block(b), saved.find_block(b));
  }
}

TEST_F(MapFile, BadFilesAreRefusedByNameAndLeaveTheMapAlone) {
  TsdfMap saved(small_config(false));
  fill(saved, 1);
  MapFileState state;
  state.visible_slots = {saved.allocated_slots().front()};
  save_map(path("good.kfmap"), saved, state);
  const std::vector<char> good = bytes_of(path("good.kfmap"));
  // A visible slot that holds no block, with a checksum that matches: caught by the contents
  // check, not only by the CRC.
  TsdfMap empty_slot_map(small_config(false));
  empty_slot_map.copy_from(saved);
  MapFileState bad_visible;
  for (int slot = 0; slot < saved.entry_count(); ++slot)
    if (saved.entries()[slot].ptr < 0) {
      bad_visible.visible_slots = {slot};
      break;
    }
  save_map(path("bad_visible.kfmap"), empty_slot_map, bad_visible);
  TsdfMap probe(small_config(false));
  EXPECT_NE(load_error(path("bad_visible.kfmap"), probe).find("corrupt visible list"),
            std::string::npos);
  EXPECT_EQ(probe.allocated_blocks(), 0);

  std::vector<std::pair<std::string, std::vector<char>>> cases;
  cases.push_back({"truncated: ", {good.begin(), good.end() - 1000}});
  cases.push_back({"shorter than the header", {good.begin(), good.begin() + 100}});
  cases.push_back({"trailing data", good});
  cases.back().second.push_back('x');
  cases.push_back({"no KFMAP signature", {'P', 'K', 3, 4, 'z', 'i', 'p', '!', 0, 0}});
  cases.push_back({"newer than this build reads (1)", good});
  cases.back().second[8] = 2;  // the version field
  cases.push_back({"corrupt: checksum", good});
  cases.back().second[good.size() / 2] ^= 0x10;  // one bit of a voxel
  for (const auto& [message, bytes] : cases) {
    write_bytes(path("bad.kfmap"), bytes);
    TsdfMap target(small_config(false));
    fill(target, 99);  // something that must survive the refusal
    TsdfMap before(small_config(false));
    before.copy_from(target);
    const std::string error = load_error(path("bad.kfmap"), target);
    EXPECT_NE(error.find(message), std::string::npos) << "want '" << message << "': " << error;
    EXPECT_NE(error.find("bad.kfmap"), std::string::npos) << error;
    EXPECT_TRUE(same_maps(before, target)) << message;
  }
  TsdfMap other(small_config(true));
  EXPECT_NE(load_error(path("good.kfmap"), other).find("map.with_color = false, this run has true"),
            std::string::npos);
  MapConfig coarse = small_config(false);
  coarse.voxel_size_m = 0.02f;
  TsdfMap coarse_map(coarse);
  EXPECT_NE(load_error(path("good.kfmap"), coarse_map).find("map.voxel_size_m = 0.01"),
            std::string::npos);
  TsdfMap any(small_config(false));
  EXPECT_NE(load_error(path("missing.kfmap"), any).find("cannot open the map file"),
            std::string::npos);
}

TEST_F(MapFile, WritesReplaceTheFileWholeAndLeaveNoTemporary) {
  TsdfMap a(small_config(false)), b(small_config(false));
  fill(a, 1);
  fill(b, 2);
  save_map(path("m.kfmap"), a, {});
  save_map(path("m.kfmap"), b, {});
  TsdfMap loaded(small_config(false));
  load_map(path("m.kfmap"), loaded);
  EXPECT_TRUE(same_maps(b, loaded));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
  try {
    save_map(path("no_such_folder/m.kfmap"), a, {});
    FAIL() << "a map written into a missing folder must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write the map file"), std::string::npos);
  }
}

}  // namespace
}  // namespace kf
