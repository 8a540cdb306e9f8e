// The evaluation directory (results.h): write_eval_dir on a dataset written with
// datasets::write_dataset, read back by read_eval_dir and by the COLMAP text reader, exact CSV
// lines, and bad input named by file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "geomloss/testing/evaluations.h"
#include "geomloss/sfm/colmap_io.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::make_fixture_dataset;
using testing::make_info;
using testing::read_file_bytes;
using testing::prediction_for;
using testing::TempDir;

void write_text(const fs::path& p, const std::string& s) { geomloss::testing::write_file(p, s); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

class EvalDirTest : public ::testing::Test {
 protected:
  EvalDirTest() : tmp_("evaldir"), dataset_(make_fixture_dataset(tmp_.path() / "data")) {}

  // frame_7 and frame_8 (test) plus frame,3 (name with a comma); frame_8 failed.
  std::vector<Prediction> results() const {
    std::vector<Prediction> r = {prediction_for(dataset_, "frame_7.png", 0.5, 10),
                                 prediction_for(dataset_, "frame,3.png", 2, 0),
                                 prediction_for(dataset_, "frame_8.png", 0, 0)};
    r[2].localized = false;
    r[2].inference_ms = 40;
    return r;
  }
  fs::path eval_dir() const { return tmp_.path() / "eval"; }

  // Writes the fixture, then replaces line `line` (1-based) of per_image.csv.
  void write_with_csv_line(std::size_t line, const std::string& replacement) {
    write_eval_dir(eval_dir(), dataset_, results(), make_info("beta", "beta = 500"), 10);
    auto lines = lines_of(read_file_bytes(eval_dir() / "per_image.csv"));
    lines.at(line - 1) = replacement;
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    write_text(eval_dir() / "per_image.csv", text);
  }

  void expect_format_error(const std::string& file, const std::string& place,
                           const std::string& detail) {
    try {
      read_eval_dir(eval_dir());
      ADD_FAILURE() << "expected a FormatError about " << detail;
    } catch (const sfm::FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find((eval_dir() / file).string()), std::string::npos) << what;
      EXPECT_NE(what.find(place), std::string::npos) << what;
      EXPECT_NE(what.find(detail), std::string::npos) << what;
    }
  }

  TempDir tmp_;
  datasets::Dataset dataset_;
};

TEST_F(EvalDirTest, TheDatasetsOwnThresholdIsRecordedAndMeasured) {
  dataset_.metadata.accuracy_threshold = datasets::AccuracyThreshold{0.6, 11};
  write_eval_dir(eval_dir(), dataset_, results(), make_info("sigma", "s"), 1);
  const nlohmann::json s = nlohmann::json::parse(read_file_bytes(eval_dir() / "summary.json"));
  EXPECT_EQ(s["accuracy_threshold"], nlohmann::json({{"position_m", 0.6}, {"rotation_deg", 11.0}}));
  // Appended to the five defaults: frame_7 (0.5 m, 10 deg) is within, frame,3 (2 m) not.
  ASSERT_EQ(s["accuracy"].size(), 6u);
  EXPECT_EQ(s["accuracy"][5], nlohmann::json({{"position_m", 0.6}, {"rotation_deg", 11.0}, {"fraction", 1.0 / 3}}));
  // One of the defaults is not repeated.
  dataset_.metadata.accuracy_threshold = datasets::AccuracyThreshold{2, 5};
  write_eval_dir(eval_dir(), dataset_, results(), make_info("sigma", "s"), 1);
  EXPECT_EQ(nlohmann::json::parse(read_file_bytes(eval_dir() / "summary.json"))["accuracy"].size(), 5u);
}

TEST_F(EvalDirTest, WritesTheContractsFilesAndReadsThemBack) {
  ASSERT_NE(dataset_.metadata.frame_offset.norm(), 0.0);  // labels are NOT centred ones
  const auto in = results();
  write_eval_dir(eval_dir(), dataset_, in,
                 make_info("beta", "beta = 500", "fixture", true, {{"beta", 500}}), 12.5);

  const auto lines = lines_of(read_file_bytes(eval_dir() / "per_image.csv"));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0],
            "image,pred_x,pred_y,pred_z,pred_qw,pred_qx,pred_qy,pred_qz,label_x,label_y,label_z,"
            "label_qw,label_qx,label_qy,label_qz,position_error_m,rotation_error_deg,inference_ms,"
            "reprojection_mean_px,reprojection_median_px,points_visible,points_in_view,right_m,down_m,forward_m,"
            "pitch_deg,yaw_deg,roll_deg");
  // frame,3: label centre (100, 199.5, 5), predicted 2 m along x, the same q. The fixture's images
  // observe no point: no reprojection error. World +x is the camera's forward (the rows of R):
  // the 2 m are (right, down, forward) = (0, 0, 2), no rotation.
  EXPECT_EQ(lines[2],
            "\"frame,3.png\",102,199.5,5,0.5,0.5,-0.5,0.5,100,199.5,5,0.5,0.5,-0.5,0.5,2,0,2.5,n/a,n/a,0,0,0,0,2,0,0,0");
  EXPECT_EQ(lines[3], "frame_8.png,,,,,,,,100,207,5,0.5,0.5,-0.5,0.5,inf,inf,40,n/a,n/a,0,0,,,,,,");

  const nlohmann::json s = nlohmann::json::parse(read_file_bytes(eval_dir() / "summary.json"));
  EXPECT_EQ(s["geomloss_eval"], 2);
  EXPECT_EQ(s["count"], 3);
  EXPECT_EQ(s["failed"], 1);
  EXPECT_DOUBLE_EQ(s["median_position_m"].get<double>(), 2.0);  // {0.5, 2, inf}
  EXPECT_EQ(s["mean_position_m"], "inf");
  EXPECT_NEAR(s["median_rotation_deg"].get<double>(), 10.0, 1e-9);  // {10, 0, inf}
  EXPECT_EQ(s["images_per_s"], 12.5);
  EXPECT_EQ(s["method"], "beta");
  EXPECT_EQ(s["settings"]["beta"], 500);
  ASSERT_EQ(s["accuracy"].size(), 5u);
  // (2 m, 5 deg): none, frame,3 lies exactly on the 2 m limit (strict "<"); (0.5 m, 5 deg):
  // none, frame_7 lies exactly on 0.5 m.
  EXPECT_EQ(s["accuracy"][2], nlohmann::json({{"position_m", 2.0}, {"rotation_deg", 5.0}, {"fraction", 0.0}}));
  EXPECT_EQ(s["accuracy"][1]["fraction"], 0.0);
  EXPECT_TRUE(s["accuracy_threshold"].is_null());  // the fixture dataset records none

  const EvalRecord back = read_eval_dir(eval_dir());
  ASSERT_EQ(back.results.size(), 3u);
  EXPECT_EQ(back.summary, s);
  EXPECT_EQ(back.results[1].image, "frame,3.png");
  EXPECT_TRUE(back.results[0].localized);
  EXPECT_FALSE(back.results[2].localized);
  EXPECT_EQ(back.results[2].inference_ms, 40);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(back.results[i].predicted_centre.isApprox(in[i].centre, 1e-9));
    EXPECT_TRUE(back.results[i].predicted_q.isApprox(in[i].q, 1e-8));
    // The labels are the dataset's own, in its original frame.
    const sfm::Image& image = dataset_.scene.images.at(i == 0 ? 7 : 3);
    EXPECT_TRUE(back.results[i].label_centre.isApprox(image.centre(), 1e-9));
    EXPECT_EQ(back.info.method_label, "beta = 500");
    EXPECT_EQ(back.info.settings["beta"], 500);
  }
}

TEST_F(EvalDirTest, PredictedImagesTxtIsACOLMAPModelOfThePredictions) {
  const auto in = results();
  write_eval_dir(eval_dir(), dataset_, in, make_info("sigma", "learned sigma"), 1);
  std::ifstream file(eval_dir() / "predicted_images.txt");
  sfm::Scene predicted;
  sfm::read_colmap_images_text(file, "predicted_images.txt", predicted);
  ASSERT_EQ(predicted.images.size(), 2u);  // the failed image has no pose
  // Ids and camera ids are the dataset's: frame,3.png is image 3, frame_7.png image 7.
  const sfm::Image& seven = predicted.images.at(7);
  EXPECT_EQ(seven.name, "frame_7.png");
  EXPECT_EQ(seven.camera_id, 7u);
  EXPECT_TRUE(seven.centre().isApprox(in[0].centre, 1e-12));
  const Eigen::Vector4d q(seven.q[0], seven.q[1], seven.q[2], seven.q[3]);
  EXPECT_TRUE(q.isApprox(in[0].q.normalized(), 1e-12));
  EXPECT_EQ(predicted.images.at(3).name, "frame,3.png");
  EXPECT_TRUE(predicted.images.at(3).points2D.empty());
}

TEST_F(EvalDirTest, ExtraColumnsFollowInOrder) {
  auto in = results();
  for (auto& r : in) r.extra_columns = {{"features_ms", 1.5}, {"total_ms", r.inference_ms}};
  write_eval_dir(eval_dir(), dataset_, in, make_info("baseline", "Active Search"), 3);
  const auto lines = lines_of(read_file_bytes(eval_dir() / "per_image.csv"));
  EXPECT_NE(lines[0].find(",roll_deg,features_ms,total_ms"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[3].substr(lines[3].size() - 31), "inf,40,n/a,n/a,0,0,,,,,,,1.5,40");
  const EvalRecord back = read_eval_dir(eval_dir());
  ASSERT_EQ(back.results[2].extra_columns.size(), 2u);
  EXPECT_EQ(back.results[2].extra_columns[0], std::make_pair(std::string("features_ms"), 1.5));

  in[1].extra_columns = {{"total_ms", 1}, {"features_ms", 2}};
  EXPECT_THROW(write_eval_dir(eval_dir(), dataset_, in, make_info("baseline", "AS"), 3),
               std::invalid_argument);
}

TEST_F(EvalDirTest, WriterRejectsBadInput) {
  auto in = results();
  auto expect_invalid = [&](const std::vector<Prediction>& r, const EvalInfo& info,
                            const std::string& detail) {
    try {
      write_eval_dir(eval_dir(), dataset_, r, info, 1);
      ADD_FAILURE() << "expected std::invalid_argument about " << detail;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(detail), std::string::npos) << e.what();
    }
  };
  expect_invalid(in, make_info("posenet", "x"), "method 'posenet' is not one of");
  EvalInfo no_settings = make_info("beta", "x");
  no_settings.settings = nlohmann::json::array();
  expect_invalid(in, no_settings, "settings");
  auto unknown = in;
  unknown[0].image = "nope.png";
  expect_invalid(unknown, make_info("beta", "x"), "'nope.png' is not in the dataset");
  auto twice = in;
  twice.push_back(in[2]);
  expect_invalid(twice, make_info("beta", "x"), "listed twice");
  auto zero_q = in;
  zero_q[0].q.setZero();
  expect_invalid(zero_q, make_info("beta", "x"), "non-zero quaternions");
  EvalInfo elsewhere = make_info("beta", "x");
  elsewhere.dataset_fingerprint = "0123abcd";
  expect_invalid(in, elsewhere, "dataset_fingerprint 0123abcd is not that of the dataset");
  EXPECT_FALSE(fs::exists(eval_dir() / "summary.json"));  // nothing half-written
}

// Every evaluation records the fingerprint of the data it was evaluated on, also when its caller
// (imported predictions, a reference predictor) gave none.
TEST_F(EvalDirTest, RecordsTheDatasetsFingerprint) {
  EvalInfo info = make_info("beta", "beta = 500");
  info.dataset_fingerprint.clear();
  write_eval_dir(eval_dir(), dataset_, results(), info, 1);
  const EvalRecord record = read_eval_dir(eval_dir());
  EXPECT_EQ(record.summary.at("dataset_fingerprint"), datasets::dataset_fingerprint(dataset_));
  EXPECT_EQ(record.info.dataset_fingerprint, datasets::dataset_fingerprint(dataset_));
}

TEST_F(EvalDirTest, ReaderNamesFileAndLine) {
  write_with_csv_line(1, "image,pred_x");
  expect_format_error("per_image.csv", "line 1", "expected the header image,pred_x,pred_y");

  write_with_csv_line(3, "frame_7.png,1,2");
  expect_format_error("per_image.csv", "line 3", "3 fields, expected 28");

  write_with_csv_line(
      2, "frame_7.png,100.5,abc,5,0.7,0,-0.7,0,100,205.5,5,0.707106781,0,-0.707106781,0,0.5,10,1,n/a,n/a,0,0,0,0,0,0,0,0");
  expect_format_error("per_image.csv", "line 2", "column 3 (pred_y) 'abc': expected a finite");

  write_with_csv_line(
      2, "frame_7.png,,1,5,0.7,0,-0.7,0,100,205.5,5,0.707106781,0,-0.707106781,0,0.5,10,1,n/a,n/a,0,0,0,0,0,0,0,0");
  expect_format_error("per_image.csv", "line 2", "all numbers or all empty");

  // Errors that do not belong to the poses (a hand-edited file).
  write_with_csv_line(2, "frame_7.png,100,205.5,5,0.707106781,0,-0.707106781,0,100,205.5,5,"
                         "0.707106781,0,-0.707106781,0,0.5,10,1,n/a,n/a,0,0,0,0,0,0,0,0");
  expect_format_error("per_image.csv", "line 2", "disagree with the poses");

  write_with_csv_line(2, "\"frame_7.png,100");
  expect_format_error("per_image.csv", "line 2", "no closing quote");

  // An empty line is a row of one field, not something to skip.
  write_with_csv_line(3, "");
  expect_format_error("per_image.csv", "line 3", "1 fields, expected 28");
}

// The reprojection error over an image's observed points, against a second implementation
// (Eigen's quaternion and a plain pinhole), through per_image.csv and summary.json and back.
TEST_F(EvalDirTest, ReprojectionErrorOverEveryObservedPoint) {
  sfm::Image& seven = dataset_.scene.images.at(7);
  for (int i = 0; i < 40; ++i) {  // frame_7 observes every point; frame,3 and frame_8 none
    sfm::Point2D p;
    p.point3D_id = static_cast<sfm::point3D_t>(1000 + i);
    seven.points2D.push_back(p);
    dataset_.scene.points3D.at(p.point3D_id).track.push_back({7, static_cast<sfm::point2D_t>(i)});
  }
  const auto in = results();
  write_eval_dir(eval_dir(), dataset_, in, make_info("sigma", "s"), 1);
  const EvalRecord back = read_eval_dir(eval_dir());
  const Eigen::Quaterniond label(seven.q[0], seven.q[1], seven.q[2], seven.q[3]);
  const Eigen::Quaterniond predicted(in[0].q[0], in[0].q[1], in[0].q[2], in[0].q[3]);
  std::vector<double> distances;
  std::size_t in_view = 0;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d g = dataset_.scene.points3D.at(static_cast<sfm::point3D_t>(1000 + i)).xyz;
    const Eigen::Vector3d a = label.normalized().toRotationMatrix() * (g - seven.centre());
    const Eigen::Vector3d b = predicted.normalized().toRotationMatrix() * (g - in[0].centre);
    ASSERT_GT(a.z(), 0);
    ASSERT_GT(b.z(), 0);  // the fixture's prediction keeps every point in front
    const Eigen::Vector2d ua(500 * a.x() / a.z() + 320, 500 * a.y() / a.z() + 240);
    const Eigen::Vector2d ub(500 * b.x() / b.z() + 320, 500 * b.y() / b.z() + 240);
    distances.push_back((ua - ub).norm());
    in_view += ub.x() >= 0 && ub.x() <= 640 && ub.y() >= 0 && ub.y() <= 480 ? 1 : 0;
  }
  std::sort(distances.begin(), distances.end());
  const double median = (distances[19] + distances[20]) / 2;
  double mean = 0;
  for (double d : distances) mean += d / 40;
  const ReprojectionError& e = back.results[0].reprojection;
  EXPECT_EQ(e.visible, 40u);
  EXPECT_EQ(e.in_view, in_view);
  EXPECT_GT(in_view, 0u);
  EXPECT_LT(in_view, 40u);  // some leave the predicted image: counted, not in view
  EXPECT_NEAR(e.median_px, median, 1e-6 * median);
  EXPECT_NEAR(e.mean_px, mean, 1e-6 * mean);
  EXPECT_FALSE(back.results[1].reprojection.available());  // frame,3 observes nothing
  EXPECT_FALSE(back.results[2].reprojection.available());
  const nlohmann::json s = nlohmann::json::parse(read_file_bytes(eval_dir() / "summary.json"));
  EXPECT_EQ(s["reprojection_images"], 1);
  EXPECT_EQ(s["reprojection_failed"], 0);
  EXPECT_NEAR(s["median_reprojection_px"].get<double>(), median, 1e-6 * median);
  EXPECT_NEAR(s["points_in_view"].get<double>(), static_cast<double>(in_view) / 40, 1e-12);
  // frame_8 failed: with observations it is a reprojection failure (+inf, none in view).
  sfm::Image& eight = dataset_.scene.images.at(8);
  eight.points2D = seven.points2D;
  for (int i = 0; i < 40; ++i) {
    dataset_.scene.points3D.at(static_cast<sfm::point3D_t>(1000 + i)).track.push_back({8, static_cast<sfm::point2D_t>(i)});
  }
  write_eval_dir(eval_dir(), dataset_, in, make_info("sigma", "s"), 1);
  const EvalRecord again = read_eval_dir(eval_dir());
  EXPECT_TRUE(again.results[2].reprojection.failed());
  EXPECT_EQ(again.results[2].reprojection.in_view, 0u);
  EXPECT_EQ(again.summary["reprojection_failed"], 1);
  EXPECT_EQ(again.summary["mean_reprojection_px"], "inf");
  // A hand-edited row whose counts disagree is named by file and line.
  auto lines = lines_of(read_file_bytes(eval_dir() / "per_image.csv"));
  const std::string row = lines[1];
  const std::string visible = ",40," + std::to_string(in_view) + ",";
  ASSERT_NE(row.find(visible), std::string::npos) << row;
  lines[1] = row.substr(0, row.find(visible)) + ",40,41," + row.substr(row.find(visible) + visible.size());
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_text(eval_dir() / "per_image.csv", text);
  expect_format_error("per_image.csv", "line 2", "points_in_view must be at most points_visible");
}

// Directories written before the metric (version 1) are still read; the metric is not available.
TEST_F(EvalDirTest, ReadsVersionOneDirectories) {
  write_eval_dir(eval_dir(), dataset_, results(), make_info("beta", "beta = 500"), 10);
  nlohmann::json j = nlohmann::json::parse(read_file_bytes(eval_dir() / "summary.json"));
  j["geomloss_eval"] = 1;
  for (const char* key : {"reprojection_images", "reprojection_failed", "median_reprojection_px",
                          "mean_reprojection_px", "points_in_view", "correlation_right_yaw", "correlation_down_pitch"}) {
    j.erase(key);
  }
  write_text(eval_dir() / "summary.json", j.dump(2));
  auto lines = lines_of(read_file_bytes(eval_dir() / "per_image.csv"));
  std::string text;
  for (const std::string& l : lines) {  // the first 18 columns (no field of the fixture holds a quoted comma after col 1)
    std::size_t at = 0;
    int commas = 0;
    bool quoted = false;
    for (; at < l.size(); ++at) {
      if (l[at] == '"') quoted = !quoted;
      if (l[at] == ',' && !quoted && ++commas == 18) break;
    }
    text += l.substr(0, at) + "\n";
  }
  write_text(eval_dir() / "per_image.csv", text);
  const EvalRecord back = read_eval_dir(eval_dir());
  ASSERT_EQ(back.results.size(), 3u);
  EXPECT_FALSE(back.results[0].reprojection.available());
  EXPECT_EQ(back.results[0].image, "frame_7.png");
  const EvalSummary s = summary_from_json(back.summary, "summary.json");
  EXPECT_TRUE(std::isnan(s.median_reprojection_px));
}

TEST_F(EvalDirTest, ReaderChecksSummaryJson) {
  write_eval_dir(eval_dir(), dataset_, results(), make_info("beta", "beta = 500"), 10);
  const std::string good = read_file_bytes(eval_dir() / "summary.json");

  write_text(eval_dir() / "summary.json", "{\n  \"count\": 3,\n  \"failed\": ,\n}\n");
  expect_format_error("summary.json", "line 3", "JSON syntax");

  nlohmann::json j = nlohmann::json::parse(good);
  j["converged"] = "yes";
  write_text(eval_dir() / "summary.json", j.dump());
  expect_format_error("summary.json", "", "'converged' must be true or false");

  j = nlohmann::json::parse(good);
  j["count"] = 4;
  write_text(eval_dir() / "summary.json", j.dump());
  expect_format_error("per_image.csv", "3 rows (1 failed)", "count 4 (failed 1)");

  j = nlohmann::json::parse(good);
  j.erase("geomloss_eval");
  write_text(eval_dir() / "summary.json", j.dump());
  expect_format_error("summary.json", "", "\"geomloss_eval\": 1 to 2");

  fs::remove(eval_dir() / "summary.json");
  expect_format_error("summary.json", "", "cannot open");
}

}  // namespace
}  // namespace geomloss::evaluation
