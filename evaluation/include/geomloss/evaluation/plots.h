// The paper's figures as PNG and SVG files, drawn by gnuplot (Debian's gnuplot-nox) run as a
// child process on a generated script (docs/evaluation.md, "Plots"). Each plot writes
// STEM.png (pngcairo), STEM.svg and the script STEM.gp beside them, so a figure can be
// restyled by editing the script and running `gnuplot STEM.gp`.
//
// Series are drawn in series_colours() order, so callers (and tests) know each curve's colour.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geomloss/evaluation/results.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::evaluation {

struct PlotOptions {
  int width = 800;   // pixels (PNG) / user units (SVG)
  int height = 600;
  // The gnuplot binary; empty: $GEOMLOSS_GNUPLOT, else "gnuplot" on PATH.
  std::string gnuplot;
};

struct PlotFiles {
  std::filesystem::path png, svg, script;
};

// "#rrggbb" colours of the first, second, ... series.
const std::vector<std::string>& series_colours();

// Cumulative distribution of one error per image, one curve per method: the fraction of
// images (failed ones included, as +inf) with error <= x. A curve whose images partly failed
// therefore ends below 1.
struct ErrorSeries {
  std::string label;
  std::vector<double> errors;  // +inf for failed images; NaN is an error
};
PlotFiles plot_error_cdf(const std::vector<ErrorSeries>& series, const std::string& x_label,
                         const std::string& title, const std::filesystem::path& stem,
                         const PlotOptions& options = {});

// Top-down map: the scene's points in grey, the label centres (series colour 1) and the
// predicted centres (series colour 2) joined by thin lines. "Up" is the mean of the label
// cameras' up directions (-y of each camera), the horizontal axes the principal directions of
// the label centres in the plane across it. At most max_points scene points are drawn (every
// k-th by id; 0: none). Failed images are left out and counted in the title.
struct MapCamera {
  Eigen::Vector3d label_centre, predicted_centre;
  Eigen::Vector4d label_q;  // w, x, y, z, world-to-camera (for "up")
  bool localized = true;
};
PlotFiles plot_camera_map(const sfm::Scene& scene, const std::vector<MapCamera>& cameras,
                          const std::string& title, const std::filesystem::path& stem,
                          const PlotOptions& options = {}, std::size_t max_points = 20000);

// The map's cameras from an evaluation's results and the dataset's scene (label q from the
// results).
std::vector<MapCamera> map_cameras(const std::vector<PoseResult>& results);

// A training run's log.jsonl (one JSON object per logged step, eval_api.md): "iteration" and
// the numeric series loss, loss_x, loss_q, loss_reprojection, s_x, s_q where present, plus
// "stage" for two-step runs. A value null or a string "nan"/"inf"/"-inf" is skipped (counted).
// When the iteration counter restarts at a new stage, the stage's iterations are shifted to
// follow the previous stage's last one.
struct TrainingLog {
  struct Series {
    std::string name;
    std::vector<std::pair<double, double>> points;  // (iteration, value)
  };
  std::vector<Series> series;        // in the order named above, present ones only
  std::vector<double> stage_starts;  // iterations where a new stage begins (after the first)
  std::size_t lines = 0, skipped_values = 0;
};
// sfm::FormatError naming the file and line for a line that is not a JSON object or lacks a
// numeric "iteration", and for a value of the wrong type.
TrainingLog read_training_log(const std::filesystem::path& log_jsonl);

// Two panels against iteration: the loss terms, and s_x, s_q (when present). Stage changes
// are dashed vertical lines.
PlotFiles plot_training_curves(const TrainingLog& log, const std::string& title,
                               const std::filesystem::path& stem, const PlotOptions& options = {});

// The paper's Figure 2: median position error (left axis, series colour 1) and median rotation
// error (right axis, series colour 2) against beta on a log axis. Points whose beta is not
// positive or whose median is infinite are left out (std::invalid_argument when none remain).
// `unit`: the dataset's length unit (EvalInfo::length_unit).
PlotFiles plot_beta_sweep(const std::vector<std::pair<double, EvalSummary>>& runs,
                          const std::string& title, const std::filesystem::path& stem,
                          const PlotOptions& options = {}, const std::string& unit = "m");

// Where the errors go (error_directions.h): two scatter panels over the localized results,
// sideways position error (right, in the dataset's units) against yaw, and vertical (down)
// against pitch, each titled with its Pearson correlation. std::invalid_argument when no result
// is localized.
PlotFiles plot_error_directions(const std::vector<PoseResult>& results, const std::string& title,
                                const std::string& units, const std::filesystem::path& stem,
                                const PlotOptions& options = {});

// Errors against training length, one curve per series (e.g. a fine-tune and its equal-budget
// control at several lengths): three panels, median position, rotation and reprojection error
// against iterations on a log axis. Points whose iterations are not positive are left out, as
// are non-finite errors from their panel (a panel with none says so); std::invalid_argument
// when no point remains.
struct LengthPoint {
  double iterations = 0;
  double position = 0, rotation_deg = 0, reprojection_px = 0;
};
struct LengthSeries {
  std::string label;
  std::vector<LengthPoint> points;
};
PlotFiles plot_errors_against_length(const std::vector<LengthSeries>& series, const std::string& title,
                                     const std::string& units, const std::filesystem::path& stem,
                                     const PlotOptions& options = {});

}  // namespace geomloss::evaluation
