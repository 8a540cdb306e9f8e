// Cambridge Landmarks (cambridge.h): name normalisation (Windows paths), label files with
// their quirks, the outlier rule, a hand-made scene folder with an NVM reconstruction, and
// the modified real label files ($GEOMLOSS_REALDATA/cambridge-labels-modified, skipped when
// unset).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/datasets/cambridge.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::datasets {
namespace {

using namespace geomloss::sfm;

namespace fs = std::filesystem;

using geomloss::testing::TempDir;

void write_text(const fs::path& p, const std::string& s) { geomloss::testing::write_file(p, s); }

TEST(sfm_cambridge, ImageNames) {
  EXPECT_EQ(cambridge_image_name("seq1/frame00001.png", "KingsCollege"), "seq1/frame00001.png");
  EXPECT_EQ(cambridge_image_name("D:/_git/posenet/PoseNet_Dataset/KingsCollege/seq7/frame00030.png", "KingsCollege"),
            "seq7/frame00030.png");
  EXPECT_EQ(cambridge_image_name("D:\\data\\kingscollege\\seq7\\frame00030.png", "KingsCollege"),
            "seq7/frame00030.png");  // backslashes, case-insensitive scene name
  EXPECT_EQ(cambridge_image_name("C:/other/place/seq2/frame00002.jpg", "ShopFacade"), "seq2/frame00002.jpg");
  EXPECT_EQ(cambridge_image_name("/abs/seq2//frame00002.jpg", ""), "seq2/frame00002.jpg");
  EXPECT_EQ(cambridge_image_name("./seq3/./f.png", "X"), "seq3/f.png");
  EXPECT_EQ(cambridge_image_name("ShopFacade/seq3/f.png", "ShopFacade"), "seq3/f.png");
  EXPECT_EQ(cambridge_image_name("a/b/c/f.png", "X"), "a/b/c/f.png");  // relative: whole
  EXPECT_EQ(cambridge_image_name("D:/f.png", "X"), "f.png");
  EXPECT_EQ(cambridge_image_name("KingsCollege", "KingsCollege"), "KingsCollege");  // the file itself
  EXPECT_THROW(cambridge_image_name("seq1/../f.png", "X"), std::invalid_argument);
  EXPECT_THROW(cambridge_image_name("D:/", "X"), std::invalid_argument);
  EXPECT_EQ(cambridge_stem("seq1/frame00001.png"), "seq1/frame00001");
  EXPECT_EQ(cambridge_stem("seq1.d/frame"), "seq1.d/frame");
  EXPECT_EQ(cambridge_stem("seq1/.hidden"), "seq1/.hidden");
}

CambridgeLabelFile parse(const std::string& text, const std::string& scene = "Scene") {
  std::istringstream in(text);
  return read_cambridge_labels(in, "labels.txt", scene);
}

TEST(sfm_cambridge, LabelFileQuirks) {
  const std::string text =
      "\xEF\xBB\xBFVisual Landmark Dataset V1\r\n"
      "ImageFile, Camera Position [X Y Z W P Q R]\r\n"
      "\r\n"
      "D:\\x\\Scene\\seq1\\frame00001.png -1.5 2 3e1 -0.5 0.5 0.5 0.5\r\n"
      "seq 2/my frame.png\t1 2 3 1 0 0 0\r\n"
      "seq1/frame00002.png nan 0 0 1 0 0 0\r\n"
      "seq1/frame00003.png 4 5 6 0.9 0.1 0.1 0.1";  // no final newline
  const CambridgeLabelFile f = parse(text);
  ASSERT_EQ(f.labels.size(), 4u);
  const CambridgeLabel& a = f.labels[0];
  EXPECT_EQ(a.file, "D:\\x\\Scene\\seq1\\frame00001.png");
  EXPECT_EQ(a.name, "seq1/frame00001.png");
  EXPECT_EQ(a.centre, Eigen::Vector3d(-1.5, 2, 30));
  EXPECT_EQ(a.q, (std::array<double, 4>{-0.5, 0.5, 0.5, 0.5}));  // qw < 0 kept as written
  EXPECT_EQ(a.line, 4u);
  EXPECT_TRUE(a.finite);
  EXPECT_EQ(f.labels[1].name, "seq 2/my frame.png");  // blanks in the name
  EXPECT_FALSE(f.labels[2].finite);
  EXPECT_EQ(f.labels[3].q, (std::array<double, 4>{0.9, 0.1, 0.1, 0.1}));  // not normalised
  EXPECT_EQ(f.labels[3].line, 7u);
}

void expect_error(const std::string& text, std::uint64_t line, const std::string& fragment) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.path(), "labels.txt");
    EXPECT_EQ(e.where(), FormatError::Where::kLine) << e.what();
    EXPECT_EQ(e.position(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(sfm_cambridge, LabelErrorsNameTheLine) {
  const std::string head = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  expect_error("seq1/f.png 1 2 3 1 0 0 0\n", 1, "title line");
  expect_error(head + "seq1/f.png 1 2 3 1 0 0\n", 4, "7 numbers");
  expect_error(head + "seq1/a.png 1 2 3 1 0 0 0\nseq1/f.png 1 2 x 1 0 0 0\n", 5, "Z (centre)");
  expect_error(head + "seq1/f.png 1 2 3 1 0 inf 0\n", 4, "Q (qy)");
  expect_error(head + "seq1/f.png 1 2 3 0 0 0 0\n", 4, "zero");
  expect_error(head + "seq1/f.png 1 2 3 1 0 0 0\n\nD:/a/Scene/seq1/f.png 1 2 3 1 0 0 0\n", 6,
               "already labelled on line 4");
  expect_error(head + "seq1/../f.png 1 2 3 1 0 0 0\n", 4, "..");
}

TEST(sfm_cambridge, OutlierRule) {
  std::vector<Eigen::Vector3d> c = {{1, 0, 0}, {2, 0, 0}, {3e9, 0, 0}, {3, 1, 0}, {1.5, 0.5, 0}};
  EXPECT_EQ(cambridge_outliers(c), (std::vector<bool>{false, false, true, false, false}));
  // m = (2, 0, 0), d_med = 1: 1e4 is kept, just beyond is not.
  c = {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {2, 1, 0}, {2, 0, 1e4}};
  EXPECT_EQ(cambridge_outliers(c), (std::vector<bool>{false, false, false, false, false}));
  c.back() = {2, 0, 1.0001e4};
  EXPECT_EQ(cambridge_outliers(c), (std::vector<bool>{false, false, false, false, true}));
  EXPECT_EQ(cambridge_outliers(c, 2e4), (std::vector<bool>{false, false, false, false, false}));
  // All centres equal but one: d_med = 0, nothing is an outlier.
  c = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {5, 5, 5}};
  EXPECT_EQ(cambridge_outliers(c), (std::vector<bool>{false, false, false, false}));
  EXPECT_TRUE(cambridge_outliers({}).empty());
}

// A GreatCourt-like folder: labels with an outlier, an NVM of 3 cameras (one unlabelled)
// and 3 points, and one PNG of a non-default size.
fs::path make_scene(const fs::path& root) {
  const fs::path dir = root / "GreatCourt";
  write_text(dir / "dataset_train.txt",
             "Visual Landmark Dataset V1\n"
             "ImageFile, Camera Position [X Y Z W P Q R]\n"
             "\n"
             "D:\\_git\\posenet\\PoseNet_Dataset\\GreatCourt\\seq1\\frame00001.png 1 0 0 0.9 0.1 0.2 0.3\n"
             "seq1/frame00002.png 2 0 0 -0.7 0.1 0.7 0.1\n"
             "seq1/frame00003.png 3000000000 0 0 1 0 0 0\n"
             "seq1/frame00004.png 3 1 0 1 0 0 0\n");
  write_text(dir / "dataset_test.txt",
             "Visual Landmark Dataset V1\r\n"
             "ImageFile, Camera Position [X Y Z W P Q R]\r\n"
             "\r\n"
             "seq2/frame00001.png 1.5 0.5 0 1 0 0 0");
  write_text(dir / "reconstruction.nvm",
             "NVM_V3\n\n3\n"
             "seq1/frame00001.jpg 1000 1 0 0 0 1.1 0 0 0.01 0\n"
             "C:/elsewhere/seq1/frame00002.jpg 1200 1 0 0 0 2 0.1 0 -0.02 0\n"
             "seq9/frame00100.jpg 900 1 0 0 0 9 9 9 0 0\n"
             "3\n"
             "1 2 3 255 0 0 2 0 5 10 20 1 6 -10 -20\n"
             "4 5 6 0 255 0 1 2 0 1 1\n"
             "7 8 9 0 0 255 2 1 1 0 0 2 2 3 3\n"
             "0\n");
  fs::create_directories(dir / "seq1");
  EXPECT_TRUE(cv::imwrite((dir / "seq1" / "frame00002.png").string(), cv::Mat(32, 64, CV_8UC3, cv::Scalar(0, 0, 0))));
  return dir;
}

TEST(sfm_cambridge, SceneFolderWithNvmGeometry) {
  TempDir tmp("cambridge");
  const fs::path dir = make_scene(tmp.path());
  const ImportedScene s = read_cambridge_scene(dir);
  EXPECT_EQ(s.metadata.source_format, geomloss::datasets::SourceFormat::kCambridge);
  EXPECT_EQ(s.metadata.units, "metres");
  EXPECT_EQ(s.metadata.images_dir, fs::absolute(dir).lexically_normal().string());
  EXPECT_EQ(s.split.train, (std::vector<std::string>{"seq1/frame00001.png", "seq1/frame00002.png",
                                                     "seq1/frame00004.png"}));
  EXPECT_EQ(s.split.test, (std::vector<std::string>{"seq2/frame00001.png"}));
  EXPECT_EQ(s.metadata.skipped.at("outlier centre"), 1u);
  EXPECT_EQ(s.metadata.skipped.at("nvm image without a label"), 1u);
  EXPECT_EQ(s.metadata.skipped.at("nvm point without an observation in a labelled image"), 1u);
  ASSERT_EQ(s.details.size(), 1u);
  EXPECT_NE(s.details[0].find("dataset_train.txt: line 6: seq1/frame00003.png"), std::string::npos) << s.details[0];

  ASSERT_EQ(s.scene.images.size(), 4u);
  const Image& a = s.scene.images.at(1);
  EXPECT_EQ(a.name, "seq1/frame00001.png");
  EXPECT_EQ(a.q, (std::array<double, 4>{0.9, 0.1, 0.2, 0.3}));  // the label's, not NVM's
  EXPECT_TRUE(a.centre().isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  const Image& b = s.scene.images.at(2);
  EXPECT_EQ(b.q[0], -0.7);
  EXPECT_TRUE(b.centre().isApprox(Eigen::Vector3d(2, 0, 0), 1e-12));
  // NVM cameras with the principal point at the image centre: default size, PNG size.
  const Camera& ca = s.scene.cameras.at(a.camera_id);
  EXPECT_EQ(ca.model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(ca.width, 1920u);
  EXPECT_EQ(ca.params, (std::vector<double>{1000, 960, 540, -0.01}));
  const Camera& cb = s.scene.cameras.at(b.camera_id);
  EXPECT_EQ(cb.width, 64u);
  EXPECT_EQ(cb.height, 32u);
  EXPECT_EQ(cb.params[1], 32);
  EXPECT_EQ(cb.params[2], 16);
  ASSERT_EQ(a.points2D.size(), 1u);
  EXPECT_EQ(a.points2D[0].xy, Eigen::Vector2d(970, 560));
  ASSERT_EQ(b.points2D.size(), 2u);
  EXPECT_EQ(b.points2D[0].xy, Eigen::Vector2d(22, -4));
  // Labelled images without NVM camera share a SIMPLE_PINHOLE with the median NVM focal.
  const Image& c = s.scene.images.at(3);
  const Image& d = s.scene.images.at(4);
  EXPECT_TRUE(c.points2D.empty());
  EXPECT_EQ(c.camera_id, d.camera_id);
  const Camera& cc = s.scene.cameras.at(c.camera_id);
  EXPECT_EQ(cc.model, CameraModelId::kSimplePinhole);
  EXPECT_EQ(cc.params, (std::vector<double>{1000, 960, 540}));
  EXPECT_NE(s.metadata.notes.at("assumed_intrinsics").find("2 labelled images"), std::string::npos);
  // Points: 1 (two labelled observations), 3 (one); 2 only in the unlabelled image.
  ASSERT_EQ(s.scene.points3D.size(), 2u);
  EXPECT_EQ(s.scene.points3D.at(1).track, (std::vector<TrackElement>{{1, 0}, {2, 0}}));
  EXPECT_EQ(s.scene.points3D.at(3).track, (std::vector<TrackElement>{{2, 1}}));
  EXPECT_EQ(s.scene.points3D.at(3).xyz, Eigen::Vector3d(7, 8, 9));

  // And it makes a dataset.
  write_dataset(tmp.path() / "ds", s.scene, s.split.train, s.split.test, s.metadata);
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_TRUE(ds.metadata.frame_offset.isApprox(Eigen::Vector3d(2, 1.0 / 3, 0), 1e-12));
  EXPECT_EQ(ds.metadata.skipped.at("outlier centre"), 1u);
  EXPECT_EQ(ds.test, (std::vector<image_t>{4}));

  // Without the NVM: labels only, one fallback camera of focal = width.
  CambridgeOptions no_nvm;
  no_nvm.use_nvm = false;
  const ImportedScene l = read_cambridge_scene(dir, no_nvm);
  EXPECT_EQ(l.scene.images.size(), 4u);
  EXPECT_TRUE(l.scene.points3D.empty());
  EXPECT_EQ(l.scene.cameras.size(), 2u);  // 1920x1080 and the 64x32 PNG
  EXPECT_EQ(l.scene.cameras.at(l.scene.images.at(1).camera_id).params[0], 1920);
}

TEST(sfm_cambridge, SceneFolderErrors) {
  TempDir tmp("cambridge");
  const fs::path dir = make_scene(tmp.path());
  write_text(dir / "dataset_test.txt",
             "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n"
             "seq2/frame00001.png 1.5 0.5 0 1 0 0 0\nseq1/frame00004.png 1 1 1 1 0 0 0\n");
  try {
    read_cambridge_scene(dir);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(fs::path(e.path()).filename(), "dataset_test.txt");
    EXPECT_EQ(e.position(), 5u);
    EXPECT_NE(e.detail().find("line 7"), std::string::npos) << e.what();
  }
  fs::remove(dir / "dataset_test.txt");
  try {
    read_cambridge_scene(dir);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(fs::path(e.path()).filename(), "dataset_test.txt");
    EXPECT_EQ(e.where(), FormatError::Where::kFile);
  }
  EXPECT_THROW(read_cambridge_scene(tmp.path() / "nope"), FormatError);
}

class sfm_cambridge_realdata : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* root = std::getenv("GEOMLOSS_REALDATA");
    if (root == nullptr || *root == '\0') {
      GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data tests skipped";
    }
    dir_ = fs::path(root) / "cambridge-labels-modified";
    if (!fs::is_directory(dir_)) GTEST_SKIP() << dir_ << " does not exist";
  }
  fs::path dir_;
};

TEST_F(sfm_cambridge_realdata, ModifiedLabelFilesParseWithTheirQuirks) {
  const CambridgeLabelFile kt = read_cambridge_labels(dir_ / "KingsCollege" / "dataset_train.txt", "KingsCollege");
  const CambridgeLabelFile ke = read_cambridge_labels(dir_ / "KingsCollege" / "dataset_test.txt", "KingsCollege");
  const CambridgeLabelFile st = read_cambridge_labels(dir_ / "ShopFacade" / "dataset_train.txt", "ShopFacade");
  const CambridgeLabelFile se = read_cambridge_labels(dir_ / "ShopFacade" / "dataset_test.txt", "ShopFacade");
  EXPECT_EQ(kt.labels.size(), 1220u);
  EXPECT_EQ(ke.labels.size(), 343u);
  EXPECT_EQ(st.labels.size(), 231u);
  EXPECT_EQ(se.labels.size(), 103u);
  std::size_t negative_w = 0;
  for (const auto& l : kt.labels) negative_w += l.q[0] < 0;
  EXPECT_EQ(negative_w, 306u);
  const CambridgeLabel& first = st.labels.front();
  EXPECT_EQ(first.file, "D:/_git/posenet/PoseNet_Dataset/ShopFacade/seq2/frame00008.png");
  EXPECT_EQ(first.name, "seq2/frame00008.png");
  EXPECT_EQ(first.centre, Eigen::Vector3d(237.1801, -1.869335, 204.4332));
  EXPECT_EQ(first.q, (std::array<double, 4>{0.924292, 0.014015, -0.380247, -0.029988}));
  EXPECT_EQ(first.line, 4u);
  // The last line has no newline.
  const CambridgeLabel& last = ke.labels.back();
  EXPECT_EQ(last.name, "seq3/frame00158.png");
  EXPECT_EQ(last.line, 346u);
  EXPECT_EQ(last.q, (std::array<double, 4>{0.093717, -0.004881, 0.995377, -0.020460}));
  const CambridgeLabel& last_train = kt.labels.back();
  EXPECT_EQ(last_train.q[0], -0.124938);
}

TEST_F(sfm_cambridge_realdata, ModifiedSceneFoldersImportLabelsOnly) {
  const ImportedScene s = read_cambridge_scene(dir_ / "KingsCollege");
  EXPECT_EQ(s.split.train.size(), 1220u);
  EXPECT_EQ(s.split.test.size(), 343u);
  EXPECT_EQ(s.scene.images.size(), 1563u);
  EXPECT_TRUE(s.metadata.skipped.empty());  // no outliers in these files
  EXPECT_TRUE(s.scene.points3D.empty());
  EXPECT_EQ(s.metadata.notes.at("geometry"), "none (no reconstruction.nvm)");
  std::size_t negative_w = 0;
  for (const auto& [id, im] : s.scene.images) negative_w += im.q[0] < 0;
  EXPECT_EQ(negative_w, 306u + 62u);  // q kept as given, train and test
  TempDir tmp("cambridge_real");
  const DatasetMetadata m = write_dataset(tmp.path() / "ds", s.scene, s.split.train, s.split.test, s.metadata);
  // The modified KingsCollege coordinates: x -218..-124, z -198..-84.
  EXPECT_LT(m.frame_offset.x(), -124);
  EXPECT_GT(m.frame_offset.x(), -218);
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_EQ(ds.train.size(), 1220u);
  const Image& im = ds.scene.images.at(ds.train.front());
  EXPECT_EQ(im.name, "seq8/frame00064.png");
  EXPECT_TRUE(im.centre().isApprox(Eigen::Vector3d(-151.4375, -1.722406, -174.1425), 1e-12));
}

TEST_F(sfm_cambridge_realdata, RealNvmMatchesLabelsByStem) {
  // A Cambridge-style folder around VisualSFM's pic22 model: labels are the NVM's own poses
  // under .png names (every 4th to test), so every image matches and the poses agree.
  const fs::path nvm = fs::path(std::getenv("GEOMLOSS_REALDATA")) / "nvm-pic22" / "model.nvm";
  if (!fs::is_regular_file(nvm)) GTEST_SKIP() << nvm << " does not exist";
  const NvmModel model = read_nvm_model(nvm);
  TempDir tmp("cambridge_nvm");
  const fs::path dir = tmp.path() / "Pic22";
  fs::create_directories(dir);
  fs::copy_file(nvm, dir / "reconstruction.nvm");
  std::ostringstream train, test;
  train.precision(17);
  test.precision(17);
  const std::string head = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  train << head;
  test << head;
  int k = 0;
  for (const auto& [id, im] : model.scene.images) {
    std::ostringstream& out = (k++ % 4 == 0) ? test : train;
    const Eigen::Vector3d c = im.centre();
    out << "D:\\data\\Pic22\\" << cambridge_stem(im.name) << ".png " << c.x() << " " << c.y() << " " << c.z()
        << " " << im.q[0] << " " << im.q[1] << " " << im.q[2] << " " << im.q[3] << "\n";
  }
  write_text(dir / "dataset_train.txt", train.str());
  write_text(dir / "dataset_test.txt", test.str());
  const ImportedScene s = read_cambridge_scene(dir);
  EXPECT_EQ(s.scene.images.size(), model.scene.images.size());
  EXPECT_EQ(s.split.test.size(), (model.scene.images.size() + 3) / 4);
  EXPECT_EQ(s.scene.points3D.size(), model.scene.points3D.size());
  EXPECT_EQ(s.scene.num_observations(), model.scene.num_observations());
  EXPECT_TRUE(s.metadata.skipped.empty());
  EXPECT_EQ(s.metadata.notes.count("assumed_intrinsics"), 0u);
  // "max centre difference D, max rotation difference A deg over N matched images"
  const std::string note = s.metadata.notes.at("label_vs_nvm");
  double centre_diff = -1, angle_diff = -1;
  ASSERT_EQ(std::sscanf(note.c_str(), "max centre difference %lf, max rotation difference %lf deg",
                        &centre_diff, &angle_diff),
            2)
      << note;
  EXPECT_GE(centre_diff, 0.0);
  EXPECT_LT(centre_diff, 1e-9) << note;
  EXPECT_GE(angle_diff, 0.0);
  EXPECT_LT(angle_diff, 1e-6) << note;
  for (const auto& [id, im] : s.scene.images) {
    EXPECT_EQ(s.scene.cameras.at(im.camera_id).params[1], 960);  // default 1920 x 1080
    EXPECT_EQ(im.points2D.size() > 0, true) << im.name;
  }
}

}  // namespace
}  // namespace geomloss::datasets
