// Predictions files (predictions.h): CSV and COLMAP images.txt written and read back exactly,
// hand-written files read as documented, a split's missing images counted as failed, and bad
// files named by file and line; and paper_results.json found among the build's data files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "geomloss/testing/evaluations.h"
#include "geomloss/evaluation/paper_results.h"
#include "geomloss/evaluation/predictions.h"
#include "geomloss/util/data_files.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::make_fixture_dataset;
using testing::prediction_for;
using testing::TempDir;

class PredictionsTest : public ::testing::Test {
 protected:
  PredictionsTest() : tmp_("predictions"), dataset_(make_fixture_dataset(tmp_.path() / "data")) {}

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = tmp_.path() / name;
    geomloss::testing::write_file(p, text);
    return p;
  }

  void expect_error(const fs::path& file, const std::string& where, const std::string& detail) {
    try {
      predictions_for_split(dataset_, "test", file);
      ADD_FAILURE() << "expected a FormatError about " << detail;
    } catch (const sfm::FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string() + ": " + where), std::string::npos) << what;
      EXPECT_NE(what.find(detail), std::string::npos) << what;
    }
  }

  TempDir tmp_;
  datasets::Dataset dataset_;
};

TEST_F(PredictionsTest, CsvRoundTripIsExact) {
  std::vector<Prediction> in = {prediction_for(dataset_, "frame_7.png", 0.1 / 3, 7),
                                prediction_for(dataset_, "frame,3.png", 2, 0),
                                prediction_for(dataset_, "frame_8.png", 0, 0)};
  in[2].localized = false;
  const fs::path file = tmp_.path() / "poses.csv";
  write_predictions_csv(file, in);
  const std::string text = geomloss::testing::read_file_bytes(file);
  EXPECT_EQ(text.substr(0, text.find('\n')), "image,x,y,z,qw,qx,qy,qz,inference_ms");
  EXPECT_NE(text.find("\n\"frame,3.png\","), std::string::npos) << text;
  EXPECT_NE(text.find("\nframe_8.png,,,,,,,,2.5\n"), std::string::npos) << text;
  std::vector<std::uint64_t> lines;
  const auto out = read_predictions(file, &lines);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(lines, (std::vector<std::uint64_t>{2, 3, 4}));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out[i].image, in[i].image);
    EXPECT_EQ(out[i].localized, in[i].localized);
    EXPECT_EQ(out[i].inference_ms, 2.5);
    if (!in[i].localized) continue;
    EXPECT_EQ(out[i].centre, in[i].centre);  // %.17g: every bit
    EXPECT_EQ(out[i].q, in[i].q);
  }
}

TEST_F(PredictionsTest, ImagesTxtHoldsTheSamePoses) {
  std::vector<Prediction> in = {prediction_for(dataset_, "frame_8.png", 0.25, 3),
                                prediction_for(dataset_, "frame_7.png", -1, 10),
                                prediction_for(dataset_, "frame_1.png", 0, 0)};
  in[2].localized = false;
  const fs::path file = tmp_.path() / "images.txt";
  write_predictions_images_txt(file, in);
  std::vector<std::uint64_t> lines;
  const auto out = read_predictions(file, &lines);
  ASSERT_EQ(out.size(), 2u);  // the image without a pose is left out
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out[i].image, in[i].image);
    EXPECT_LT((out[i].centre - in[i].centre).norm(), 1e-12);
    EXPECT_LT((out[i].q - in[i].q.normalized()).norm(), 1e-15);
  }
  // Ids 1 and 2 in the given order, camera 1, the points line empty.
  const std::string text = geomloss::testing::read_file_bytes(file);
  EXPECT_NE(text.find("\n1 "), std::string::npos);
  EXPECT_NE(text.find(" 1 frame_8.png\n\n2 "), std::string::npos) << text;
}

TEST_F(PredictionsTest, AHandWrittenCsvAgainstTheSplit) {
  // frame_7 in the model frame rotated by 180 degrees in q's sign, frame_8 left out.
  const sfm::Image& seven = dataset_.scene.images.at(7);
  const Eigen::Vector3d c = seven.centre();
  const fs::path file = write("mine.csv", "\xEF\xBB\xBFimage,x,y,z,qw,qx,qy,qz\r\n"
                                          "frame_7.png," + std::to_string(c.x()) + "," + std::to_string(c.y()) +
                                          "," + std::to_string(c.z()) + ",-1,-1,1,-1\r\n");
  const SplitPredictions s = predictions_for_split(dataset_, "test", file);
  ASSERT_EQ(s.predictions.size(), 2u);
  EXPECT_EQ(s.predictions[0].image, "frame_7.png");
  EXPECT_TRUE(s.predictions[0].localized);
  EXPECT_EQ(s.predictions[0].q, Eigen::Vector4d(-1, -1, 1, -1));
  EXPECT_EQ(s.predictions[1].image, "frame_8.png");
  EXPECT_FALSE(s.predictions[1].localized);
  EXPECT_EQ(s.missing, std::vector<std::string>{"frame_8.png"});
  const EvalSummary summary = summarize(results_against_labels(dataset_, s.predictions));
  EXPECT_EQ(summary.failed, 1u);
  // The pose is the label (q = -2 x the label's q): errors 0 for frame_7.
  const auto results = results_against_labels(dataset_, s.predictions);
  EXPECT_LT(position_error_m(results[0]), 1e-5);
  EXPECT_LT(rotation_error_deg(results[0]), 1e-6);
}

TEST_F(PredictionsTest, BadFilesAreNamedByFileAndLine) {
  expect_error(write("a.csv", "image,x,y,z,qw,qx,qy\n"), "line 1", "expected the header image,x,y,z,qw,qx,qy,qz");
  expect_error(write("b.csv", "image,x,y,z,qw,qx,qy,qz\nframe_7.png,1,2,3,1,0,0\n"), "line 2", "7 fields, expected 8");
  expect_error(write("c.csv", "image,x,y,z,qw,qx,qy,qz\nframe_7.png,1,2,,1,0,0,0\n"), "line 2", "all numbers or all empty");
  expect_error(write("d.csv", "image,x,y,z,qw,qx,qy,qz\nframe_7.png,1,2,abc,1,0,0,0\n"), "line 2",
               "column 4 (z) 'abc': expected a finite number");
  expect_error(write("e.csv", "image,x,y,z,qw,qx,qy,qz\nframe_7.png,1,2,3,0,0,0,0\n"), "line 2", "quaternion is zero");
  expect_error(write("f.csv", "image,x,y,z,qw,qx,qy,qz\nframe_7.png,1,2,3,1,0,0,0\n\nframe_7.png,,,,,,,\n"), "line 4",
               "'frame_7.png' is listed twice");
  expect_error(write("g.csv", "image,x,y,z,qw,qx,qy,qz\nframe_1.png,1,2,3,1,0,0,0\n"), "line 2",
               "'frame_1.png' is not in the test split");
  expect_error(write("h.csv", ""), "empty file", "");
  expect_error(write("i.txt", "1 1 0 0 0 0 0 0 1 frame_7.png\n\n2 1 0 0 0 0 0 0 1 nope.png\n\n"), "line 3",
               "'nope.png' is not in the test split");
  EXPECT_THROW(predictions_for_split(dataset_, "val", write("j.csv", "image,x,y,z,qw,qx,qy,qz\n")), std::invalid_argument);
}

TEST(DataFiles, PaperResultsAreTheBuildsCopyAndTheEnvironmentMovesThem) {
  // This test binary lies in BUILD/tests/evaluation: the data is BUILD/share/geomloss.
  const fs::path found = default_paper_results_path();
  EXPECT_EQ(found.filename(), "paper_results.json");
  EXPECT_EQ(found.parent_path().filename(), "geomloss");
  EXPECT_EQ(found.parent_path().parent_path().filename(), "share");
  EXPECT_TRUE(fs::is_regular_file(found)) << found;
  EXPECT_FALSE(read_paper_results(found).paper.empty());
  ::setenv("GEOMLOSS_DATA_DIR", "/nonexistent/data", 1);
  EXPECT_EQ(util::data_search_path(), std::vector<fs::path>{"/nonexistent/data"});
  EXPECT_EQ(default_paper_results_path(), fs::path("/nonexistent/data/paper_results.json"));
  ::unsetenv("GEOMLOSS_DATA_DIR");
  EXPECT_EQ(default_paper_results_path(), found);
}

}  // namespace
}  // namespace geomloss::evaluation
