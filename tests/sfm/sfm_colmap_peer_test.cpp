// The real `colmap` 3.8 binary as a peer: models written by our writers are converted by
// `colmap model_converter` (TXT and BIN), read back by our readers and compared; and our
// writers, in COLMAP's record order, must produce exactly the bytes COLMAP writes.
// Skips when `colmap` is not on PATH.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

namespace fs = std::filesystem;
using testing::read_file_bytes;

bool colmap_on_path() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string p = path;
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = p.find(':', start);
    const std::string dir = p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && ::access((fs::path(dir) / "colmap").c_str(), X_OK) == 0) return true;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return false;
}

class sfm_colmap_peer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!colmap_on_path()) GTEST_SKIP() << "`colmap` is not on PATH: the COLMAP peer tests are skipped";
    dir_ = fs::temp_directory_path() / ("geomloss_sfm_peer_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  // colmap model_converter --input_path in --output_path out --output_type TXT|BIN
  void convert(const fs::path& in, const fs::path& out, const char* type) {
    fs::create_directories(out);
    const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap model_converter --input_path '" +
                            in.string() + "' --output_path '" + out.string() + "' --output_type " +
                            type + " > '" + (out / "colmap.log").string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_EQ(rc, 0) << cmd << "\n" << read_file_bytes(out / "colmap.log");
  }

  fs::path dir_;
};

// Same cameras, observations and tracks exactly; rotations and centres to 1e-9 relative.
void expect_agree(const Scene& ours, const Scene& theirs) { testing::expect_same_content(ours, theirs, 1e-9); }

void expect_files_equal_ours(const Scene& ours, ColmapFormat format, const fs::path& colmap_dir) {
  const auto bytes = testing::write_model_bytes(ours, format, {IdOrder::kColmap});
  const char* ext = format == ColmapFormat::kBinary ? ".bin" : ".txt";
  EXPECT_SAME_BYTES(bytes.cameras, read_file_bytes(colmap_dir / (std::string("cameras") + ext)));
  EXPECT_SAME_BYTES(bytes.images, read_file_bytes(colmap_dir / (std::string("images") + ext)));
  EXPECT_SAME_BYTES(bytes.points3D, read_file_bytes(colmap_dir / (std::string("points3D") + ext)));
}

TEST_F(sfm_colmap_peer, OurTextModelThroughColmap) {
  const Scene scene = testing::make_synthetic_scene();
  write_colmap_model(scene, dir_ / "ours_txt", ColmapFormat::kText);
  convert(dir_ / "ours_txt", dir_ / "colmap_bin", "BIN");
  convert(dir_ / "ours_txt", dir_ / "colmap_txt", "TXT");
  const Scene from_bin = read_colmap_model(dir_ / "colmap_bin");
  const Scene from_txt = read_colmap_model(dir_ / "colmap_txt");
  expect_agree(scene, from_bin);
  expect_agree(scene, from_txt);
  // COLMAP reads our text in file order into its hash maps and writes in their order:
  // with IdOrder::kColmap our writers give the same bytes.
  const Scene ours_read = read_colmap_model(dir_ / "ours_txt");
  expect_files_equal_ours(ours_read, ColmapFormat::kBinary, dir_ / "colmap_bin");
  expect_files_equal_ours(ours_read, ColmapFormat::kText, dir_ / "colmap_txt");
}

TEST_F(sfm_colmap_peer, OurBinaryModelThroughColmap) {
  const Scene scene = testing::make_synthetic_scene(11);
  write_colmap_model(scene, dir_ / "ours_bin", ColmapFormat::kBinary);
  convert(dir_ / "ours_bin", dir_ / "colmap_txt", "TXT");
  convert(dir_ / "ours_bin", dir_ / "colmap_bin", "BIN");
  expect_agree(scene, read_colmap_model(dir_ / "colmap_txt"));
  expect_agree(scene, read_colmap_model(dir_ / "colmap_bin"));
  const Scene ours_read = read_colmap_model(dir_ / "ours_bin");
  expect_files_equal_ours(ours_read, ColmapFormat::kText, dir_ / "colmap_txt");
  expect_files_equal_ours(ours_read, ColmapFormat::kBinary, dir_ / "colmap_bin");
}

}  // namespace
}  // namespace geomloss::sfm
