#include "knobfusion/map/map_file.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "knobfusion/core/error.hpp"

namespace kf {
namespace {

static_assert(std::endian::native == std::endian::little,
              "map files are little-endian; a big-endian build would need byte swaps");

constexpr char kMagic[8] = {'K', 'F', 'M', 'A', 'P', '\r', '\n', '\x1a'};
constexpr std::size_t kHeaderBytes = 216;  // docs/map_format.md

// The header's fields in file order (docs/map_format.md).
struct Header {
  std::uint32_t version = kMapFileVersion;
  std::uint32_t header_bytes = kHeaderBytes;
  float voxel_size_m = 0, mu_m = 0;
  std::int32_t max_weight = 0, block_size = KF_BLOCK_SIZE, num_buckets = 0, excess_size = 0,
               num_blocks = 0;
  std::uint32_t with_color = 0;
  std::int32_t allocated_blocks = 0, used_excess = 0;
  std::uint32_t entry_bytes = sizeof(kf_hash_entry), voxel_bytes = sizeof(kf_voxel);
  double T_W_C[16] = {};
  double timestamp_s = 0;
  std::uint64_t frames = 0;
  std::int32_t visible_count = 0;
  std::uint32_t reserved = 0;
};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  std::vector<unsigned char> bytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<unsigned char>& b) : bytes_(b) {}
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }

 private:
  const std::vector<unsigned char>& bytes_;
  std::size_t at_ = sizeof(kMagic);
};

std::vector<unsigned char> header_bytes(const Header& h) {
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(h.version);
  w.put(h.header_bytes);
  w.put(h.voxel_size_m);
  w.put(h.mu_m);
  for (std::int32_t v : {h.max_weight, h.block_size, h.num_buckets, h.excess_size, h.num_blocks})
    w.put(v);
  w.put(h.with_color);
  w.put(h.allocated_blocks);
  w.put(h.used_excess);
  w.put(h.entry_bytes);
  w.put(h.voxel_bytes);
  for (double v : h.T_W_C) w.put(v);
  w.put(h.timestamp_s);
  w.put(h.frames);
  w.put(h.visible_count);
  w.put(h.reserved);
  return w.bytes;
}

Header parse_header(const std::vector<unsigned char>& bytes) {
  Reader r(bytes);
  Header h;
  h.version = r.get<std::uint32_t>();
  h.header_bytes = r.get<std::uint32_t>();
  h.voxel_size_m = r.get<float>();
  h.mu_m = r.get<float>();
  h.max_weight = r.get<std::int32_t>();
  h.block_size = r.get<std::int32_t>();
  h.num_buckets = r.get<std::int32_t>();
  h.excess_size = r.get<std::int32_t>();
  h.num_blocks = r.get<std::int32_t>();
  h.with_color = r.get<std::uint32_t>();
  h.allocated_blocks = r.get<std::int32_t>();
  h.used_excess = r.get<std::int32_t>();
  h.entry_bytes = r.get<std::uint32_t>();
  h.voxel_bytes = r.get<std::uint32_t>();
  for (double& v : h.T_W_C) v = r.get<double>();
  h.timestamp_s = r.get<double>();
  h.frames = r.get<std::uint64_t>();
  h.visible_count = r.get<std::int32_t>();
  h.reserved = r.get<std::uint32_t>();
  return h;
}

std::size_t entry_count(const Header& h) {
  return static_cast<std::size_t>(h.num_buckets) + static_cast<std::size_t>(h.excess_size);
}
std::size_t pool_bytes(const Header& h) {
  return static_cast<std::size_t>(h.allocated_blocks) * KF_BLOCK_VOXELS * sizeof(kf_voxel);
}
std::size_t expected_size(const Header& h) {
  return kHeaderBytes + entry_count(h) * sizeof(kf_hash_entry) +
         pool_bytes(h) * (h.with_color ? 2 : 1) +
         static_cast<std::size_t>(h.visible_count) * sizeof(std::int32_t) + sizeof(std::uint32_t);
}

std::uint32_t crc_of(const unsigned char* data, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {  // zlib's length is a uInt
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, data, chunk);
    data += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

void check_configuration(const std::string& path, const Header& h, const MapConfig& c) {
  const auto differs = [&](const char* setting, auto file, auto run) {
    if (file != run)
      throw InputError(path, fmt::format("the map was made with map.{} = {}, this run has {} "
                                         "(set it to the map's)",
                                         setting, file, run));
  };
  differs("voxel_size_m", h.voxel_size_m, c.voxel_size_m);
  differs("mu_m", h.mu_m, c.mu_m);
  differs("max_weight", h.max_weight, c.max_weight);
  differs("num_buckets", h.num_buckets, c.num_buckets);
  differs("excess_size", h.excess_size, c.excess_size);
  differs("num_blocks", h.num_blocks, c.num_blocks);
  differs("with_color", h.with_color != 0, c.with_color);
}

void check_contents(const std::string& path, const Header& h, const kf_hash_entry* entries,
                    const std::int32_t* visible) {
  if (h.allocated_blocks < 0 || h.allocated_blocks > h.num_blocks || h.used_excess < 0 ||
      h.used_excess > h.excess_size)
    throw InputError(path,
                     fmt::format("corrupt header: {} blocks of {}, {} excess entries of {}",
                                 h.allocated_blocks, h.num_blocks, h.used_excess, h.excess_size));
  for (std::size_t i = 0; i < entry_count(h); ++i) {
    const kf_hash_entry& e = entries[i];
    if (e.ptr < KF_ENTRY_EMPTY || e.ptr >= h.allocated_blocks || e.offset < 0 ||
        e.offset > h.used_excess)
      throw InputError(path, fmt::format("corrupt hash entry {}: block {}, chain offset {}", i,
                                         e.ptr, e.offset));
  }
  for (std::int32_t i = 0; i < h.visible_count; ++i) {
    std::int32_t slot;
    std::memcpy(&slot, visible + i, sizeof slot);
    if (slot < 0 || static_cast<std::size_t>(slot) >= entry_count(h) || entries[slot].ptr < 0)
      throw InputError(path, fmt::format("corrupt visible list: slot {} holds no block", slot));
  }
  Pose T;
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) T.matrix()(r, col) = h.T_W_C[r * 4 + col];
  if (!is_valid_pose(T, 1e-6)) throw InputError(path, "corrupt header: the pose is not rigid");
}

std::vector<unsigned char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path, "cannot open the map file");
  const std::streamsize size = in.tellg();
  std::vector<unsigned char> bytes(static_cast<std::size_t>(std::max<std::streamsize>(size, 0)));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) throw InputError(path, "read error");
  return bytes;
}

}  // namespace

void save_map(const std::string& path, const TsdfMap& map, const MapFileState& state) {
  const MapConfig& c = map.config();
  Header h;
  h.voxel_size_m = c.voxel_size_m;
  h.mu_m = c.mu_m;
  h.max_weight = c.max_weight;
  h.num_buckets = c.num_buckets;
  h.excess_size = c.excess_size;
  h.num_blocks = c.num_blocks;
  h.with_color = c.with_color ? 1 : 0;
  h.allocated_blocks = map.allocated_blocks();
  h.used_excess = map.used_excess_entries();
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) h.T_W_C[r * 4 + col] = state.T_W_C.matrix()(r, col);
  h.timestamp_s = state.timestamp_s;
  h.frames = state.frames;
  h.visible_count = static_cast<std::int32_t>(state.visible_slots.size());

  const std::vector<unsigned char> head = header_bytes(h);
  const auto* entries = reinterpret_cast<const unsigned char*>(map.entries());
  const auto* voxels = reinterpret_cast<const unsigned char*>(map.voxels());
  const auto* colors = reinterpret_cast<const unsigned char*>(map.colors());
  const std::size_t entry_bytes = entry_count(h) * sizeof(kf_hash_entry);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32_combine(crc, crc_of(head.data(), head.size()), static_cast<z_off_t>(head.size()));
  crc = crc32_combine(crc, crc_of(entries, entry_bytes), static_cast<z_off_t>(entry_bytes));
  crc = crc32_combine(crc, crc_of(voxels, pool_bytes(h)), static_cast<z_off_t>(pool_bytes(h)));
  if (h.with_color)
    crc = crc32_combine(crc, crc_of(colors, pool_bytes(h)), static_cast<z_off_t>(pool_bytes(h)));
  const auto* visible = reinterpret_cast<const unsigned char*>(state.visible_slots.data());
  const std::size_t visible_bytes = state.visible_slots.size() * sizeof(std::int32_t);
  crc = crc32_combine(crc, crc_of(visible, visible_bytes), static_cast<z_off_t>(visible_bytes));
  const auto checksum = static_cast<std::uint32_t>(crc);

  const std::string temporary = fmt::format("{}.tmp-{}", path, getpid());
  std::FILE* f = std::fopen(temporary.c_str(), "wb");
  if (f == nullptr)
    throw InputError(path, fmt::format("cannot write the map file ({})", std::strerror(errno)));
  const auto write = [&](const void* data, std::size_t n) {
    return n == 0 || std::fwrite(data, 1, n, f) == n;
  };
  bool ok = write(head.data(), head.size()) && write(entries, entry_bytes) &&
            write(voxels, pool_bytes(h)) && (!h.with_color || write(colors, pool_bytes(h))) &&
            write(visible, visible_bytes) && write(&checksum, sizeof checksum) &&
            std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  ok = (std::fclose(f) == 0) && ok;
  std::error_code renamed;
  if (ok) std::filesystem::rename(temporary, path, renamed);
  if (!ok || renamed) {
    const std::string why = renamed ? renamed.message() : std::strerror(errno);
    std::filesystem::remove(temporary, renamed);
    throw InputError(path, fmt::format("cannot write the map file ({})", why));
  }
}

namespace {

// A map file read whole and checked against a map configuration; the pointers are into bytes.
struct ValidMapFile {
  std::vector<unsigned char> bytes;
  Header header;
  const kf_hash_entry* entries = nullptr;
  const unsigned char* pool = nullptr;
  const std::int32_t* visible = nullptr;
};

ValidMapFile read_valid(const std::string& path, const MapConfig& config) {
  ValidMapFile file;
  file.bytes = read_all(path);
  const std::vector<unsigned char>& bytes = file.bytes;
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(path, "not a knobfusion map file (no KFMAP signature)");
  if (bytes.size() < kHeaderBytes + sizeof(std::uint32_t))
    throw InputError(path,
                     fmt::format("truncated: {} bytes, shorter than the header", bytes.size()));
  const Header h = file.header = parse_header(bytes);
  if (h.version > kMapFileVersion)
    throw InputError(path, fmt::format("map file version {} is newer than this build reads ({})",
                                       h.version, kMapFileVersion));
  if (h.version == 0 || h.header_bytes != kHeaderBytes)
    throw InputError(
        path, fmt::format("corrupt header: version {}, header size {}", h.version, h.header_bytes));
  if (h.block_size != KF_BLOCK_SIZE || h.entry_bytes != sizeof(kf_hash_entry) ||
      h.voxel_bytes != sizeof(kf_voxel))
    throw InputError(path, fmt::format("written for {}^3-voxel blocks, {}-byte hash entries and "
                                       "{}-byte voxels; this build has {}, {} and {}",
                                       h.block_size, h.entry_bytes, h.voxel_bytes, KF_BLOCK_SIZE,
                                       sizeof(kf_hash_entry), sizeof(kf_voxel)));
  if (h.num_buckets <= 0 || h.excess_size < 0 || h.allocated_blocks < 0 || h.visible_count < 0)
    throw InputError(path, "corrupt header: negative sizes");
  const std::size_t want = expected_size(h);
  if (bytes.size() != want)
    throw InputError(
        path, fmt::format("{}: {} bytes, the header announces {}",
                          bytes.size() < want ? "truncated" : "trailing data", bytes.size(), want));
  std::uint32_t stored;
  std::memcpy(&stored, bytes.data() + want - sizeof stored, sizeof stored);
  const std::uint32_t computed = crc_of(bytes.data(), want - sizeof stored);
  if (stored != computed)
    throw InputError(
        path, fmt::format("corrupt: checksum {:08x}, the contents give {:08x}", stored, computed));
  check_configuration(path, h, config);
  file.entries = reinterpret_cast<const kf_hash_entry*>(bytes.data() + kHeaderBytes);
  file.pool = bytes.data() + kHeaderBytes + entry_count(h) * sizeof(kf_hash_entry);
  file.visible =
      reinterpret_cast<const std::int32_t*>(file.pool + pool_bytes(h) * (h.with_color ? 2 : 1));
  check_contents(path, h, file.entries, file.visible);
  return file;
}

MapFileState state_of(const ValidMapFile& file) {
  const Header& h = file.header;
  MapFileState state;
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) state.T_W_C.matrix()(r, col) = h.T_W_C[r * 4 + col];
  state.timestamp_s = h.timestamp_s;
  state.frames = h.frames;
  state.visible_slots.resize(static_cast<std::size_t>(h.visible_count));
  if (h.visible_count > 0)
    std::memcpy(state.visible_slots.data(), file.visible, state.visible_slots.size() * sizeof(int));
  return state;
}

}  // namespace

MapFileState load_map(const std::string& path, TsdfMap& map) {
  const ValidMapFile file = read_valid(path, map.config());
  const Header& h = file.header;
  map.restore(
      std::vector<kf_hash_entry>(file.entries, file.entries + entry_count(h)),
      reinterpret_cast<const kf_voxel*>(file.pool),
      h.with_color ? reinterpret_cast<const kf_voxel_rgb*>(file.pool + pool_bytes(h)) : nullptr,
      h.allocated_blocks, h.used_excess);
  return state_of(file);
}

MapFileState check_map_file(const std::string& path, const MapConfig& config) {
  return state_of(read_valid(path, config));
}

}  // namespace kf
