#pragma once
// Helpers shared by the tests: temporary folders and small file writers.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "knobfusion/core/data_dir.hpp"

namespace kf::test {

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("kf_test_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// fr1/xyz from the shared data folder ($KF_DATA_DIR overrides).
inline std::string tum_fr1_xyz_dir() {
  return shared_data_dir() + "/tum_fr1_xyz";
}

}  // namespace kf::test
