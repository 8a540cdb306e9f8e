// Real COLMAP 3.8 reconstructions ($GEOMLOSS_REALDATA/colmap-*/bin and txt, written by
// `colmap mapper` and `colmap model_converter`): the bin model and its txt twin agree
// exactly, and our writers reproduce COLMAP's files byte for byte. Skips when
// GEOMLOSS_REALDATA is not set.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

namespace fs = std::filesystem;
using testing::read_file_bytes;

class sfm_colmap_realdata : public geomloss::testing::RealdataSetTest {};

TEST_P(sfm_colmap_realdata, BinAndTxtAgreeExactly) {
  const Scene bin = read_colmap_model(set_ / "bin");
  const Scene txt = read_colmap_model(set_ / "txt");
  EXPECT_TRUE(bin.source.cameras.binary);
  EXPECT_FALSE(txt.source.cameras.binary);
  EXPECT_GT(bin.images.size(), 5u);
  EXPECT_GT(bin.points3D.size(), 500u);
  testing::expect_same_content(bin, txt);
}

TEST_P(sfm_colmap_realdata, BinaryWriterReproducesTheMapperFiles) {
  const Scene bin = read_colmap_model(set_ / "bin");
  const auto ours = testing::write_model_bytes(bin, ColmapFormat::kBinary, {IdOrder::kAsRead});
  EXPECT_SAME_BYTES(ours.cameras, read_file_bytes(set_ / "bin" / "cameras.bin"));
  EXPECT_SAME_BYTES(ours.images, read_file_bytes(set_ / "bin" / "images.bin"));
  EXPECT_SAME_BYTES(ours.points3D, read_file_bytes(set_ / "bin" / "points3D.bin"));
  // In id order the files differ only by the order of records: same content.
  const auto sorted = testing::write_model_bytes(bin, ColmapFormat::kBinary);
  EXPECT_EQ(sorted.points3D.size(), ours.points3D.size());
  testing::expect_same_content(testing::read_model_bytes(sorted, ColmapFormat::kBinary), bin);
}

TEST_P(sfm_colmap_realdata, TextWriterReproducesColmapText) {
  // COLMAP wrote txt/ by reading bin/ (model_converter): kColmap on the bin model.
  const Scene bin = read_colmap_model(set_ / "bin");
  const auto from_bin = testing::write_model_bytes(bin, ColmapFormat::kText, {IdOrder::kColmap});
  EXPECT_SAME_BYTES(from_bin.cameras, read_file_bytes(set_ / "txt" / "cameras.txt"));
  EXPECT_SAME_BYTES(from_bin.images, read_file_bytes(set_ / "txt" / "images.txt"));
  EXPECT_SAME_BYTES(from_bin.points3D, read_file_bytes(set_ / "txt" / "points3D.txt"));
  // And the txt model written back in its own order.
  const Scene txt = read_colmap_model(set_ / "txt");
  const auto as_read = testing::write_model_bytes(txt, ColmapFormat::kText, {IdOrder::kAsRead});
  EXPECT_SAME_BYTES(as_read.images, read_file_bytes(set_ / "txt" / "images.txt"));
  EXPECT_SAME_BYTES(as_read.points3D, read_file_bytes(set_ / "txt" / "points3D.txt"));
}

INSTANTIATE_TEST_SUITE_P(sets, sfm_colmap_realdata,
                         ::testing::Values("colmap-sacre-coeur", "colmap-kermit", "colmap-et"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string n = info.param;
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace geomloss::sfm
