// Photos as the SfM model saw them, end to end through the built `geomloss`: the real et photos
// ($GEOMLOSS_REALDATA, skipped when unset) with an EXIF orientation tag added to each (as phone
// photos carry) import with --images (each decoded at its camera's 640 x 480, as stored) and
// localise exactly as the untagged photos do; a photo really rotated to 480 x 640 is an import
// error naming the file and both sizes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/testing/command.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/images.h"
#include "geomloss/testing/realdata.h"

#ifndef GEOMLOSS_BINARY
#error "GEOMLOSS_BINARY must name the geomloss executable"
#endif

namespace {

namespace fs = std::filesystem;
using geomloss::testing::run_command;
using geomloss::testing::TempDir;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// Imports colmap-et with the photos in `photos` and localises its test images; the summary.
nlohmann::json import_and_localise(const fs::path& set, const fs::path& photos, const fs::path& work) {
  const auto import = run_command(std::string(GEOMLOSS_BINARY) + " import --format colmap --input " + q(set / "bin") +
                                  " --images " + q(photos) + " --test-every 3 --out " + q(work / "data"));
  EXPECT_EQ(import.exit_code, 0) << import.output;
  EXPECT_NE(import.output.find("images_checked: 9 listed images found in"), std::string::npos) << import.output;
  const auto localize = run_command(std::string(GEOMLOSS_BINARY) + " localize --quiet --data " + q(work / "data") +
                                    " --database " + q(set / "database.db") + " --out " + q(work / "eval"));
  EXPECT_EQ(localize.exit_code, 0) << localize.output;
  return nlohmann::json::parse(geomloss::testing::read_file_bytes(work / "eval" / "summary.json"));
}

TEST(LocalizerExifPhotos, OrientationTagsChangeNothing) {
  REQUIRE_REALDATA("colmap-et");
  TempDir tmp("exif_cli");
  const fs::path originals = set.parent_path() / "photos-et";
  std::size_t tagged = 0;
  for (const auto& e : fs::directory_iterator(originals)) {
    if (e.path().extension() != ".jpg") continue;
    const std::string bytes = geomloss::testing::read_file_bytes(e.path());
    geomloss::testing::write_file(tmp.path() / "tagged" / e.path().filename(),
                                  geomloss::testing::with_exif_orientation(bytes, 6));
    ++tagged;
  }
  ASSERT_EQ(tagged, 9u);
  // OpenCV's default decode would turn the tagged photos to 480 x 640.
  const cv::Mat rotated = cv::imread((tmp.path() / "tagged" / "et000.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(rotated.empty());
  EXPECT_EQ(rotated.cols, 480);

  const nlohmann::json plain = import_and_localise(set, originals, tmp.path() / "plain");
  const nlohmann::json with_tags = import_and_localise(set, tmp.path() / "tagged", tmp.path() / "tags");
  EXPECT_EQ(plain["count"], 3);
  EXPECT_EQ(plain["failed"], 0);
  EXPECT_EQ(with_tags["failed"], plain["failed"]);
  EXPECT_DOUBLE_EQ(with_tags["median_position_m"].get<double>(), plain["median_position_m"].get<double>());
  EXPECT_DOUBLE_EQ(with_tags["median_rotation_deg"].get<double>(), plain["median_rotation_deg"].get<double>());

  // A photo that really is 480 x 640 now: the import names it and both sizes.
  fs::copy(originals, tmp.path() / "turned");
  cv::Mat image = cv::imread((originals / "et004.jpg").string(), cv::IMREAD_COLOR);
  cv::rotate(image, image, cv::ROTATE_90_CLOCKWISE);
  cv::imwrite((tmp.path() / "turned" / "et004.jpg").string(), image);
  const auto r = run_command(std::string(GEOMLOSS_BINARY) + " import --format colmap --input " + q(set / "bin") +
                             " --images " + q(tmp.path() / "turned") + " --out " + q(tmp.path() / "turned-data"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find((tmp.path() / "turned" / "et004.jpg").string() +
                          ": the image is 480 x 640 pixels as stored, but its camera is 640 x 480"),
            std::string::npos)
      << r.output;
  // A missing one likewise.
  fs::remove(tmp.path() / "turned" / "et004.jpg");
  const auto missing = run_command(std::string(GEOMLOSS_BINARY) + " import --format colmap --input " + q(set / "bin") +
                                   " --images " + q(tmp.path() / "turned") + " --out " + q(tmp.path() / "missing"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("et004.jpg: no such image file"), std::string::npos) << missing.output;
}

}  // namespace
