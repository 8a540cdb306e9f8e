// The canonical dataset directory (dataset.h): write/read round trip with known offsets and
// lists, the deterministic split, errors naming file and line, image sizes from headers,
// and the real COLMAP models ($GEOMLOSS_REALDATA/colmap-*/bin, skipped when unset).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/datasets/image_header.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/splits.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::datasets {
namespace {

using namespace geomloss::sfm;

namespace fs = std::filesystem;

using geomloss::testing::TempDir;

void write_text(const fs::path& p, const std::string& s) { geomloss::testing::write_file(p, s); }

std::string read_text(const fs::path& p) { return testing::read_file_bytes(p); }

// Four images with known centres, one camera, two points with tracks.
Scene small_scene() {
  Scene s;
  Camera cam;
  cam.id = 3;
  cam.model = CameraModelId::kPinhole;
  cam.width = 640;
  cam.height = 480;
  cam.params = {500, 510, 320, 240};
  s.cameras[cam.id] = cam;
  const Eigen::Vector3d centres[] = {{1, 2, 3}, {3, 2, 1}, {5, 8, -1}, {-100, 0, 7}};
  const char* names[] = {"b.png", "a.png", "sub dir/c.png", "d.png"};
  for (int i = 0; i < 4; ++i) {
    Image im;
    im.id = static_cast<image_t>(10 + i);
    im.name = names[i];
    im.camera_id = 3;
    im.q = {0.5, -0.5, 0.5, -0.5};
    if (i == 1) im.q = {-0.8, 0, 0.6, 0};  // qw < 0 is kept
    im.set_centre(centres[i]);
    im.points2D.resize(2);
    s.images[im.id] = im;
  }
  for (int p = 0; p < 2; ++p) {
    Point3D pt;
    pt.id = static_cast<point3D_t>(100 + p);
    pt.xyz = Eigen::Vector3d(p, 1, 10);
    for (image_t id = 10; id < 14; ++id) {
      s.images[id].points2D[static_cast<std::size_t>(p)].point3D_id = pt.id;
      s.images[id].points2D[static_cast<std::size_t>(p)].xy = Eigen::Vector2d(10.0 * id, p);
      pt.track.push_back({id, static_cast<point2D_t>(p)});
    }
    s.points3D[pt.id] = pt;
  }
  return s;
}

DatasetMetadata basic_metadata() {
  DatasetMetadata m;
  m.source_format = geomloss::datasets::SourceFormat::kSynthetic;
  m.source_path = "/somewhere/model";
  m.units = "metres";
  m.skipped["thing"] = 2;
  m.notes["split"] = "by hand";
  return m;
}

TEST(sfm_dataset, WriteReadRoundTripWithKnownOffsetAndLists) {
  TempDir tmp("dataset");
  const fs::path dir = tmp.path() / "ds";
  const Scene scene = small_scene();
  const DatasetMetadata written =
      write_dataset(dir, scene, {"b.png", "sub dir/c.png", "a.png"}, {"d.png"}, basic_metadata());
  // Mean of (1,2,3), (5,8,-1), (3,2,1): the test image (-100, 0, 7) does not count.
  EXPECT_NEAR(written.frame_offset.x(), 3.0, 1e-12);
  EXPECT_NEAR(written.frame_offset.y(), 4.0, 1e-12);
  EXPECT_NEAR(written.frame_offset.z(), 1.0, 1e-12);
  EXPECT_EQ(written.counts.images, 4u);
  EXPECT_EQ(written.counts.train, 3u);
  EXPECT_EQ(written.counts.test, 1u);
  EXPECT_EQ(written.counts.points, 2u);
  EXPECT_EQ(written.counts.observations, 8u);
  EXPECT_EQ(read_text(dir / "train.txt"), "b.png\nsub dir/c.png\na.png\n");
  EXPECT_EQ(read_text(dir / "test.txt"), "d.png\n");
  EXPECT_TRUE(fs::is_regular_file(dir / "model" / "cameras.bin"));
  EXPECT_TRUE(fs::is_regular_file(dir / "model" / "images.bin"));
  EXPECT_TRUE(fs::is_regular_file(dir / "model" / "points3D.bin"));

  const Dataset ds = read_dataset(dir);
  EXPECT_EQ(ds.metadata.source_format, geomloss::datasets::SourceFormat::kSynthetic);
  EXPECT_EQ(ds.metadata.source_path, "/somewhere/model");
  EXPECT_EQ(ds.metadata.units, "metres");
  EXPECT_EQ(ds.metadata.images_dir, "images");
  EXPECT_EQ(ds.images_path(), dir / "images");
  EXPECT_EQ(ds.metadata.skipped.at("thing"), 2u);
  EXPECT_EQ(ds.metadata.notes.at("split"), "by hand");
  EXPECT_EQ(ds.metadata.frame_offset, written.frame_offset);  // exact: JSON round-trips doubles
  EXPECT_EQ(ds.train, (std::vector<image_t>{10, 12, 11}));
  EXPECT_EQ(ds.test, (std::vector<image_t>{13}));
  testing::expect_same_content(ds.scene, scene);
  EXPECT_EQ(ds.scene.images.at(11).q[0], -0.8);  // not moved to w >= 0
  const Eigen::Vector3d label = ds.label_centre(13);
  EXPECT_NEAR(label.x(), -103.0, 1e-9);
  EXPECT_NEAR(label.y(), -4.0, 1e-9);
  EXPECT_NEAR(label.z(), 6.0, 1e-9);
}

TEST(sfm_dataset, SplitsByNameAndAnEmptyOneSaysHowToMakeIt) {
  Dataset d;
  d.dir = "/data/kermit";
  d.train = {1, 2};
  EXPECT_EQ(split_ids(d, "train"), (std::vector<geomloss::sfm::image_t>{1, 2}));
  try {
    split_ids(d, "test");
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the test split of the dataset /data/kermit is empty (/data/kermit/test.txt lists no image)"),
              std::string::npos) << what;
    EXPECT_NE(what.find("--test-every N"), std::string::npos) << what;
    EXPECT_NE(what.find("--test-list FILE"), std::string::npos) << what;
  }
  EXPECT_THROW(split_ids(d, "validation"), std::invalid_argument);
}

TEST(sfm_dataset, AbsoluteImagesDirIsKept) {
  TempDir tmp("dataset");
  DatasetMetadata m = basic_metadata();
  m.images_dir = "/data/photos";
  write_dataset(tmp.path() / "ds", small_scene(), {"a.png"}, {}, m);
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_EQ(ds.images_path(), fs::path("/data/photos"));
  EXPECT_TRUE(ds.test.empty());
  EXPECT_EQ(read_text(tmp.path() / "ds" / "test.txt"), "");
}

TEST(sfm_dataset, SplitEveryNthByName) {
  Scene s;
  for (int i = 0; i < 10; ++i) {
    Image im;
    im.id = static_cast<image_t>(100 - i);  // ids in the opposite order of the names
    im.name = "img" + std::to_string(i) + ".jpg";
    s.images[im.id] = im;
  }
  const SplitNames split = split_every_nth(s, 4);
  EXPECT_EQ(split.test, (std::vector<std::string>{"img0.jpg", "img4.jpg", "img8.jpg"}));
  EXPECT_EQ(split.train.size(), 7u);
  EXPECT_EQ(split.train.front(), "img1.jpg");
  const SplitNames all = split_every_nth(s, 0);
  EXPECT_TRUE(all.test.empty());
  EXPECT_EQ(all.train.size(), 10u);
  const SplitNames one = split_every_nth(s, 1);
  EXPECT_TRUE(one.train.empty());
}

TEST(sfm_dataset, SplitFromTestList) {
  TempDir tmp("dataset");
  const Scene scene = small_scene();
  write_text(tmp.path() / "t.txt", "d.png\r\n\nb.png");
  const SplitNames split = split_from_test_list(scene, tmp.path() / "t.txt");
  EXPECT_EQ(split.test, (std::vector<std::string>{"b.png", "d.png"}));
  EXPECT_EQ(split.train, (std::vector<std::string>{"a.png", "sub dir/c.png"}));
  write_text(tmp.path() / "bad.txt", "d.png\nnope.png\n");
  try {
    split_from_test_list(scene, tmp.path() / "bad.txt");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.where(), FormatError::Where::kLine);
    EXPECT_EQ(e.position(), 2u);
    EXPECT_NE(std::string(e.what()).find("nope.png"), std::string::npos) << e.what();
  }
}

TEST(sfm_dataset, SplitFromTestListTakesBundlerLines) {
  // Dubrovnik 6K's list.query.txt and Bundler's list.txt: "name" or "name 0 focal"; a name
  // with a blank keeps it when no "<integer> <number>" pair ends the line.
  TempDir tmp("dataset");
  const Scene scene = small_scene();
  write_text(tmp.path() / "t.txt", "d.png 0 1280.00000\nsub dir/c.png\n  b.png 0 7e2  \r\n");
  const SplitNames split = split_from_test_list(scene, tmp.path() / "t.txt");
  EXPECT_EQ(split.test, (std::vector<std::string>{"b.png", "d.png", "sub dir/c.png"}));
  EXPECT_EQ(split.train, (std::vector<std::string>{"a.png"}));
  // The same name twice, once with its focal: the second line is named.
  write_text(tmp.path() / "twice.txt", "a.png\na.png 0 500\n");
  try {
    split_from_test_list(scene, tmp.path() / "twice.txt");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.position(), 2u);
    EXPECT_NE(std::string(e.what()).find("already listed on line 1"), std::string::npos) << e.what();
  }
  // A focal that is not a number is part of the name, which the model does not have.
  write_text(tmp.path() / "bad.txt", "a.png 0 x\n");
  try {
    split_from_test_list(scene, tmp.path() / "bad.txt");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'a.png 0 x' is not in the model"), std::string::npos) << e.what();
  }
}

TEST(sfm_dataset, AccuracyThresholdAndKeysDirRoundTrip) {
  TempDir tmp("dataset");
  DatasetMetadata m = basic_metadata();
  m.accuracy_threshold = AccuracyThreshold{10, 10};
  m.keys_dir = "/data/Dubrovnik6K";
  write_dataset(tmp.path() / "d", small_scene(), {"a.png", "b.png"}, {"d.png"}, m);
  const Dataset ds = read_dataset(tmp.path() / "d");
  ASSERT_TRUE(ds.metadata.accuracy_threshold.has_value());
  EXPECT_EQ(ds.metadata.accuracy_threshold->position_m, 10);
  EXPECT_EQ(ds.metadata.accuracy_threshold->rotation_deg, 10);
  EXPECT_EQ(ds.keys_path(), fs::path("/data/Dubrovnik6K"));
  // Without them: none, and no key in the file.
  write_dataset(tmp.path() / "e", small_scene(), {"a.png"}, {}, basic_metadata());
  const Dataset e = read_dataset(tmp.path() / "e");
  EXPECT_FALSE(e.metadata.accuracy_threshold.has_value());
  EXPECT_TRUE(e.keys_path().empty());
  EXPECT_EQ(read_text(tmp.path() / "e" / "metadata.json").find("accuracy_threshold"), std::string::npos);
  // A threshold that is not two positive numbers is refused on both sides.
  m.accuracy_threshold = AccuracyThreshold{0, 5};
  EXPECT_THROW(write_dataset(tmp.path() / "f", small_scene(), {"a.png"}, {}, m), std::invalid_argument);
  std::string text = read_text(tmp.path() / "d" / "metadata.json");
  text.replace(text.find("\"rotation_deg\": 10"), 18, "\"rotation_deg\": -1");
  write_text(tmp.path() / "d" / "metadata.json", text);
  try {
    read_dataset(tmp.path() / "d");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'accuracy_threshold' must be an object with a positive number "
                                         "'rotation_deg'"),
              std::string::npos)
        << e.what();
  }
}

TEST(sfm_dataset, WriterRejectsBadSplits) {
  TempDir tmp("dataset");
  const Scene scene = small_scene();
  const DatasetMetadata m = basic_metadata();
  EXPECT_THROW(write_dataset(tmp.path() / "1", scene, {"a.png", "zz.png"}, {}, m), std::invalid_argument);
  EXPECT_THROW(write_dataset(tmp.path() / "2", scene, {"a.png", "a.png"}, {}, m), std::invalid_argument);
  EXPECT_THROW(write_dataset(tmp.path() / "3", scene, {"a.png"}, {"a.png"}, m), std::invalid_argument);
  EXPECT_THROW(write_dataset(tmp.path() / "4", scene, {}, {"a.png"}, m), std::invalid_argument);
  // Source formats are a closed set: metadata.json's names map both ways, others are none.
  EXPECT_FALSE(parse_source_format("ply").has_value());
  for (SourceFormat f : {SourceFormat::kColmap, SourceFormat::kNvm, SourceFormat::kBundler, SourceFormat::kCambridge,
                         SourceFormat::kSevenScenes, SourceFormat::kDubrovnik, SourceFormat::kSynthetic,
                         SourceFormat::kKapture}) {
    EXPECT_EQ(parse_source_format(source_format_name(f)), f);
  }
  EXPECT_EQ(source_format_name(SourceFormat::kKapture), "kapture");
  EXPECT_EQ(source_format_name(SourceFormat::kSevenScenes), "7scenes");
  Scene dup = scene;
  dup.images.at(13).name = "a.png";
  EXPECT_THROW(write_dataset(tmp.path() / "6", dup, {"b.png"}, {}, m), std::invalid_argument);
  // An existing dataset is not replaced unless asked.
  write_dataset(tmp.path() / "7", scene, {"a.png"}, {}, m);
  EXPECT_THROW(write_dataset(tmp.path() / "7", scene, {"b.png"}, {}, m), std::runtime_error);
  WriteDatasetOptions overwrite;
  overwrite.overwrite = true;
  write_dataset(tmp.path() / "7", scene, {"b.png"}, {"a.png"}, m, overwrite);
  EXPECT_EQ(read_dataset(tmp.path() / "7").train, (std::vector<image_t>{10}));
}

// Writes a valid dataset, applies `edit`, and returns the FormatError read_dataset throws.
template <typename Edit>
FormatError read_error(Edit edit) {
  TempDir tmp("dataset");
  const fs::path dir = tmp.path() / "ds";
  write_dataset(dir, small_scene(), {"b.png", "a.png"}, {"d.png"}, basic_metadata());
  edit(dir);
  try {
    read_dataset(dir);
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "read_dataset did not throw";
  return FormatError("", "none");
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const std::size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

TEST(sfm_dataset, ReaderErrorsNameFileAndLine) {
  {
    const FormatError e = read_error([](const fs::path& d) { write_text(d / "train.txt", "b.png\n\nq.png\n"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "train.txt");
    EXPECT_EQ(e.position(), 3u);
    EXPECT_NE(e.detail().find("'q.png' is not in the model"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) { write_text(d / "train.txt", "b.png\r\na.png\r\nb.png\r\n"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "train.txt");
    EXPECT_EQ(e.position(), 3u);
    EXPECT_NE(e.detail().find("already listed (line 1)"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) { write_text(d / "test.txt", "d.png\na.png\n"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "test.txt");
    EXPECT_EQ(e.position(), 2u);
    EXPECT_NE(e.detail().find("train.txt line 2"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) { fs::remove(d / "test.txt"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "test.txt");
    EXPECT_EQ(e.where(), FormatError::Where::kFile);
  }
  {
    const FormatError e = read_error([](const fs::path& d) { fs::remove(d / "model" / "points3D.bin"); });
    EXPECT_NE(std::string(e.what()).find("model"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) { fs::remove(d / "metadata.json"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "metadata.json");
  }
  {
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "metadata.json", replace_once(read_text(d / "metadata.json"), "\"units\"", "\"units\" ,,"));
    });
    EXPECT_EQ(fs::path(e.path()).filename(), "metadata.json");
    EXPECT_EQ(e.where(), FormatError::Where::kLine);
    EXPECT_EQ(e.position(), 11u);  // the line of "units" in the written file
    EXPECT_NE(e.detail().find("not valid JSON"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "metadata.json",
                 replace_once(read_text(d / "metadata.json"), "\"geomloss_dataset\": 1", "\"geomloss_dataset\": 2"));
    });
    EXPECT_EQ(e.position(), 2u);
    EXPECT_NE(e.detail().find("unsupported"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "metadata.json", replace_once(read_text(d / "metadata.json"), "\"points\": 2", "\"points\": 3"));
    });
    EXPECT_EQ(e.where(), FormatError::Where::kLine);
    EXPECT_EQ(e.position(), 17u);
    EXPECT_NE(e.detail().find("counts.points is 3, but model/ holds 2"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "metadata.json", replace_once(read_text(d / "metadata.json"), "\"frame_offset\"", "\"offset\""));
    });
    EXPECT_NE(e.detail().find("missing key 'frame_offset'"), std::string::npos) << e.what();
  }
  {
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "metadata.json", replace_once(read_text(d / "metadata.json"), "\"metres\"", "\"feet\""));
    });
    EXPECT_NE(e.detail().find("units"), std::string::npos) << e.what();
  }
  {
    // Moving an image between splits without updating the metadata is caught.
    const FormatError e = read_error([](const fs::path& d) {
      write_text(d / "train.txt", "b.png\na.png\nd.png\n");
      write_text(d / "test.txt", "");
    });
    EXPECT_NE(e.detail().find("counts.train is 2, but train.txt holds 3"), std::string::npos) << e.what();
  }
}

TEST(sfm_dataset, ImageSizeFromPngAndJpegHeaders) {
  TempDir tmp("dataset");
  const cv::Mat rgb(37, 53, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(1234));
  ASSERT_TRUE(cv::imwrite((tmp.path() / "a.png").string(), rgb));
  ASSERT_TRUE(cv::imwrite((tmp.path() / "d.png").string(), depth));
  ASSERT_TRUE(cv::imwrite((tmp.path() / "b.jpg").string(), rgb));
  write_text(tmp.path() / "junk.png", "not an image at all");
  EXPECT_EQ(read_image_size(tmp.path() / "a.png"), std::make_pair(std::uint64_t(53), std::uint64_t(37)));
  EXPECT_EQ(read_image_size(tmp.path() / "d.png"), std::make_pair(std::uint64_t(64), std::uint64_t(48)));
  EXPECT_EQ(read_image_size(tmp.path() / "b.jpg"), std::make_pair(std::uint64_t(53), std::uint64_t(37)));
  EXPECT_FALSE(read_image_size(tmp.path() / "junk.png").has_value());
  EXPECT_FALSE(read_image_size(tmp.path() / "missing.png").has_value());
}

class sfm_dataset_realdata : public geomloss::testing::RealdataSetTest {};

TEST_P(sfm_dataset_realdata, ImportsAndReadsBackTheSamePoses) {
  const Scene scene = read_colmap_model(set_ / "bin");
  const SplitNames split = split_every_nth(scene, 8);
  ASSERT_FALSE(split.test.empty());
  TempDir tmp("dataset_real");
  DatasetMetadata m;
  m.source_format = geomloss::datasets::SourceFormat::kColmap;
  m.source_path = (set_ / "bin").string();
  write_dataset(tmp.path() / "ds", scene, split.train, split.test, m);
  const Dataset ds = read_dataset(tmp.path() / "ds");
  testing::expect_same_content(ds.scene, scene);
  ASSERT_EQ(ds.scene.images.size(), scene.images.size());
  for (const auto& [id, image] : scene.images) {
    const Image& back = ds.scene.images.at(id);
    EXPECT_EQ(back.q, image.q);
    EXPECT_EQ(back.t, image.t);
  }
  EXPECT_EQ(ds.train.size() + ds.test.size(), scene.images.size());
  std::vector<image_t> train_ids;
  for (const auto& [id, image] : scene.images) {
    if (std::find(split.train.begin(), split.train.end(), image.name) != split.train.end()) train_ids.push_back(id);
  }
  EXPECT_TRUE(ds.metadata.frame_offset.isApprox(mean_centre(scene, train_ids), 1e-12));
}

INSTANTIATE_TEST_SUITE_P(Sets, sfm_dataset_realdata,
                         ::testing::Values("colmap-kermit", "colmap-et", "colmap-sacre-coeur"));

}  // namespace
}  // namespace geomloss::datasets
