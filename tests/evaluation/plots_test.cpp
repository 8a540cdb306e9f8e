// The plots (plots.h) drawn by the real gnuplot: files of the requested size whose pixels
// hold each series' colour (and none of a colour not drawn); the training log reader.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "geomloss/testing/evaluations.h"
#include "plot_test_support.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::count_pixels;
using testing::expect_plot;
using testing::parse_hex;
using testing::TempDir;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The map's scene-point grey (#b8b0a0): warm, so antialiased black, blue or red edges never
// produce it exactly.
const testing::Rgb kPointGrey{0xb8, 0xb0, 0xa0};

cv::Mat load(const fs::path& png) { return cv::imread(png.string(), cv::IMREAD_COLOR); }

TEST(evaluation_plots, ErrorCdfHasOneCurvePerMethodInItsColour) {
  TempDir tmp("plots");
  PlotOptions options;
  options.width = 640;
  options.height = 480;
  const std::vector<ErrorSeries> series = {{"beta = 500", {0.5, 1.0, 1.5, 2.0, 4.0}},
                                           {"baseline", {0.1, 0.2, kInf, 0.3}}};
  const PlotFiles files =
      plot_error_cdf(series, "position error (m)", "CDF", tmp.path() / "cdf_position", options);
  const auto& c = series_colours();
  expect_plot(files, 640, 480, {c[0], c[1]});
  // A colour that no series uses is absent: the pixel count can fail.
  EXPECT_EQ(count_pixels(load(files.png), parse_hex(c[2])), 0);
}

TEST(evaluation_plots, BetaSweepDrawsBothAxes) {
  TempDir tmp("plots");
  std::vector<std::pair<double, EvalSummary>> runs;
  for (double beta : {100.0, 250.0, 500.0, 750.0, 1000.0, 2000.0}) {
    EvalSummary s;
    s.median_position_m = 1 + 100 / beta;
    s.median_rotation_deg = 1 + beta / 1000;
    runs.emplace_back(beta, s);
  }
  runs[2].second.median_position_m = kInf;  // a run that failed: left out, not drawn at inf
  const PlotFiles files = plot_beta_sweep(runs, "beta sweep", tmp.path() / "beta", {});
  expect_plot(files, 800, 600, {series_colours()[0], series_colours()[1]});
  EXPECT_THROW(plot_beta_sweep({{-1, EvalSummary{}}}, "t", tmp.path() / "bad", {}),
               std::invalid_argument);
}

TEST(evaluation_plots, ErrorDirectionsScatterBothPairsWithTheirCorrelations) {
  TempDir tmp("plots");
  std::vector<PoseResult> results;
  for (double t : {0.1, 0.5, -0.3, 0.8, -0.6}) {
    PoseResult r;
    r.image = "x";
    r.predicted_centre = Eigen::Vector3d(t, 0.2 * t * t, 0);  // right t, down 0.2 t^2 (label at identity)
    const double half = t * M_PI / 180;                        // a yaw of 2t degrees
    r.predicted_q = Eigen::Vector4d(std::cos(half), 0, std::sin(half), 0);
    results.push_back(r);
  }
  PoseResult failed;
  failed.image = "lost";
  failed.localized = false;
  results.push_back(failed);  // left out
  const PlotFiles files = plot_error_directions(results, "directions", "m", tmp.path() / "dirs", {});
  expect_plot(files, 1100, 500, {series_colours()[0], series_colours()[1]}, 8);  // five small dots each
  const std::string script = geomloss::testing::read_file_bytes(files.script);
  EXPECT_NE(script.find("Pearson r = 1.00"), std::string::npos);  // right against yaw: exactly linear
  EXPECT_NE(script.find("Pearson r = n/a"), std::string::npos);   // no pitch at all: undefined
  EXPECT_NE(script.find("position error to the right (m)"), std::string::npos);
  EXPECT_THROW(plot_error_directions({failed}, "t", "m", tmp.path() / "none", {}), std::invalid_argument);
}

// Two arms at three lengths each: both colours drawn in each of the three panels (the script
// holds each panel's data), a third colour nowhere; a point at 0 iterations or an infinite
// error is left out, not drawn.
TEST(evaluation_plots, ErrorsAgainstLengthDrawEachArmInThreePanels) {
  TempDir tmp("plots");
  const std::vector<LengthSeries> series = {
      {"control", {{200, 0.30, 8.1, 30}, {2000, 0.27, 7.0, 25}, {6400, 0.25, 6.5, 24}}},
      {"fine-tune", {{6400, 0.41, 11.5, 25.5}, {200, 0.34, 8.7, 29}, {2000, 0.40, 11.1, kInf}, {0, 9, 9, 9}}}};
  const PlotFiles files = plot_errors_against_length(series, "lengths", "m", tmp.path() / "lengths", {});
  const auto& c = series_colours();
  expect_plot(files, 1500, 520, {c[0], c[1]});
  EXPECT_EQ(count_pixels(load(files.png), parse_hex(c[2])), 0);
  const std::string script = geomloss::testing::read_file_bytes(files.script);
  // Sorted by iterations; the fine-tune's infinite reprojection error and its 0-iteration point left out.
  EXPECT_NE(script.find("$position1 << EOD\n200 0.34\n2000 0.4\n6400 0.41\nEOD"), std::string::npos) << script;
  EXPECT_NE(script.find("$reprojection1 << EOD\n200 29\n6400 25.5\nEOD"), std::string::npos) << script;
  EXPECT_NE(script.find("median position error (m)"), std::string::npos);
  EXPECT_NE(script.find("median reprojection error (px)"), std::string::npos);
  // No reprojection error anywhere (every run failed on some image): that panel says so.
  const std::vector<LengthSeries> no_pixels = {{"a", {{10, 1, 2, kInf}, {20, 0.5, 1, kInf}}}};
  const PlotFiles empty = plot_errors_against_length(no_pixels, "no pixels", "m", tmp.path() / "no_pixels", {});
  expect_plot(empty, 1500, 520, {c[0]});
  EXPECT_NE(geomloss::testing::read_file_bytes(empty.script).find("no finite value"), std::string::npos);
  EXPECT_THROW(plot_errors_against_length({{"none", {{0, 1, 1, 1}}}}, "t", "m", tmp.path() / "none", {}),
               std::invalid_argument);
}

TEST(evaluation_plots, TrainingCurvesFromALog) {
  TempDir tmp("plots");
  const fs::path log_path = tmp.path() / "log.jsonl";
  {
    std::ofstream out(log_path);
    for (int i = 0; i <= 20; ++i) {
      out << nlohmann::json({{"iteration", i * 10}, {"loss", 5.0 / (1 + i)},
                             {"loss_x", 3.0 / (1 + i)}, {"loss_q", 0.2 / (1 + i)},
                             {"s_x", -0.1 * i}, {"s_q", -0.2 * i}, {"lr", 1e-4},
                             {"stage", "sigma"}})
                 .dump()
          << "\n";
    }
    // The second stage counts from 0 again, and one step diverged.
    for (int i = 0; i <= 10; ++i) {
      out << nlohmann::json({{"iteration", i * 10}, {"loss", 2.0 / (1 + i)},
                             {"loss_reprojection", i == 3 ? nlohmann::json("nan")
                                                          : nlohmann::json(9.0 / (1 + i))},
                             {"stage", "reprojection"}})
                 .dump()
          << "\n";
    }
  }
  const TrainingLog log = read_training_log(log_path);
  EXPECT_EQ(log.lines, 32u);
  EXPECT_EQ(log.skipped_values, 1u);
  ASSERT_EQ(log.stage_starts.size(), 1u);
  EXPECT_EQ(log.stage_starts[0], 201);  // shifted after the first stage's last step (200)
  ASSERT_EQ(log.series.size(), 6u);
  EXPECT_EQ(log.series[0].name, "loss");
  EXPECT_EQ(log.series[0].points.size(), 32u);
  EXPECT_EQ(log.series[0].points.back().first, 301);
  EXPECT_EQ(log.series[3].name, "loss_reprojection");
  EXPECT_EQ(log.series[3].points.size(), 10u);
  const PlotFiles files = plot_training_curves(log, "training", tmp.path() / "training", {});
  // Loss panel: loss, loss_x, loss_q, loss_reprojection; s panel: s_x, s_q (colours 0, 1).
  const auto& c = series_colours();
  expect_plot(files, 800, 600, {c[0], c[1], c[2], c[3]});
}

TEST(evaluation_plots, TrainingLogErrorsNameTheLine) {
  TempDir tmp("plots");
  const fs::path log_path = tmp.path() / "log.jsonl";
  auto expect_error = [&](const std::string& text, const std::string& detail) {
    std::ofstream(log_path, std::ios::trunc) << text;
    try {
      read_training_log(log_path);
      ADD_FAILURE() << "expected a FormatError about " << detail;
    } catch (const sfm::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(detail), std::string::npos) << e.what();
    }
  };
  expect_error("{\"iteration\": 1, \"loss\": 2}\n{\"iteration\": 2, \"loss\": 2\n",
               "line 2: expected one JSON object per line");
  expect_error("{\"iteration\": 1, \"loss\": 2}\n\n{\"loss\": 2}\n",
               "line 3: expected a numeric \"iteration\"");
  expect_error("{\"iteration\": 1, \"loss\": [2]}\n", "line 1: \"loss\" is [2]: expected a number");
}

TEST(evaluation_plots, CameraMapShowsLabelsPredictionsAndGreyPoints) {
  TempDir tmp("plots");
  const datasets::Dataset dataset = testing::make_fixture_dataset(tmp.path() / "data");
  std::vector<Prediction> predictions;
  for (const auto& [id, image] : dataset.scene.images) {
    predictions.push_back(testing::prediction_for(dataset, image.name, 0.8, 3));
  }
  std::vector<PoseResult> results = results_against_labels(dataset, predictions);
  results[4].localized = false;
  PlotOptions options;
  options.width = 500;
  options.height = 500;
  const PlotFiles files = plot_camera_map(dataset.scene, map_cameras(results), "map",
                                          tmp.path() / "map", options);
  expect_plot(files, 500, 500, {series_colours()[0], series_colours()[1]}, 10);
  EXPECT_GT(count_pixels(load(files.png), kPointGrey), 20);  // the scene's points
  EXPECT_NE(testing::read_file_bytes(files.script).find("(1 failed image(s) not shown)"),
            std::string::npos);
  // Without points, no grey.
  const PlotFiles bare = plot_camera_map(dataset.scene, map_cameras(results), "map",
                                         tmp.path() / "bare", options, 0);
  EXPECT_EQ(count_pixels(load(bare.png), kPointGrey), 0);
}

TEST(evaluation_plots, GnuplotFailureIsReported) {
  TempDir tmp("plots");
  PlotOptions options;
  options.gnuplot = "/bin/false";
  try {
    plot_error_cdf({{"a", {1}}}, "x", "t", tmp.path() / "f", options);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exited with status 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("f.gp"), std::string::npos) << e.what();
  }
  options.gnuplot = (tmp.path() / "no-such-gnuplot").string();
  EXPECT_THROW(plot_error_cdf({{"a", {1}}}, "x", "t", tmp.path() / "g", options),
               std::runtime_error);
  EXPECT_THROW(plot_error_cdf({{"a", {std::nan("")}}}, "x", "t", tmp.path() / "h", {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace geomloss::evaluation
