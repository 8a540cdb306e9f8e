// Files in tests: a temporary folder per test, whole-file reads and byte comparisons with
// useful messages.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace geomloss::testing {

// A fresh folder under the system temp directory for one test, removed with everything in it.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("geomloss_" + tag + "_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `bytes` to `path` (its folder created, the file replaced).
inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// A stream buffer that cannot seek, as a pipe: readers cannot check counts against the bytes
// left first.
class PipeBuf : public std::streambuf {
 public:
  explicit PipeBuf(std::string data) : data_(std::move(data)) {
    setg(data_.data(), data_.data(), data_.data() + data_.size());
  }

 private:
  std::string data_;
};

// Empty when equal; else the first differing offset with a little context.
inline std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return {};
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  auto context = [&](const std::string& s) {
    const std::size_t from = i < 40 ? 0 : i - 40;
    std::string c = s.substr(from, 80);
    for (char& ch : c) {
      if (static_cast<unsigned char>(ch) < 0x20 && ch != '\n') ch = '?';
    }
    return c;
  };
  return "sizes " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
         ", first difference at byte " + std::to_string(i) + "\n--- a: ..." + context(a) +
         "\n--- b: ..." + context(b);
}

#define EXPECT_SAME_BYTES(a, b) EXPECT_EQ(::geomloss::testing::first_difference((a), (b)), "")

}  // namespace geomloss::testing
