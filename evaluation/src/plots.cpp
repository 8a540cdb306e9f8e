// Error CDFs, training curves, the beta sweep, error directions and errors against training
// length (plots.h); the map is camera_map.cpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/evaluation/error_directions.h"
#include "geomloss/evaluation/plots.h"
#include "gnuplot.h"

namespace geomloss::evaluation {

using detail::data_block;
using detail::gnuplot_quote;

const std::vector<std::string>& series_colours() {
  static const std::vector<std::string> colours = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                   "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return colours;
}

namespace {

const std::string& colour(std::size_t i) { return series_colours()[i % series_colours().size()]; }

std::string line_style(std::size_t i) {
  return fmt::format("lw 2 lc rgb '{}'", colour(i));
}

}  // namespace

PlotFiles plot_error_cdf(const std::vector<ErrorSeries>& series, const std::string& x_label,
                         const std::string& title, const std::filesystem::path& stem,
                         const PlotOptions& options) {
  if (series.empty()) throw std::invalid_argument("plot_error_cdf: no series");
  double x_max = 0;
  for (const ErrorSeries& s : series) {
    if (s.errors.empty()) throw std::invalid_argument("plot_error_cdf: series '" + s.label + "' is empty");
    for (double e : s.errors) {
      if (std::isnan(e) || e < 0) {
        throw std::invalid_argument("plot_error_cdf: series '" + s.label +
                                    "' holds a NaN or negative error");
      }
      if (std::isfinite(e)) x_max = std::max(x_max, e);
    }
  }
  x_max = x_max > 0 ? x_max * 1.05 : 1;
  std::string body;
  std::string plot = "plot ";
  for (std::size_t k = 0; k < series.size(); ++k) {
    std::vector<double> sorted = series[k].errors;
    std::sort(sorted.begin(), sorted.end());
    const double n = static_cast<double>(sorted.size());
    std::vector<std::vector<double>> rows = {{0, 0}};
    std::size_t i = 0;
    for (; i < sorted.size() && std::isfinite(sorted[i]); ++i) {
      rows.push_back({sorted[i], static_cast<double>(i + 1) / n});
    }
    rows.push_back({x_max, static_cast<double>(i) / n});  // flat to the right edge
    body += data_block(fmt::format("cdf{}", k), rows);
    plot += fmt::format("{}$cdf{} using 1:2 with steps {} title {}", k == 0 ? "" : ", ", k,
                        line_style(k), gnuplot_quote(series[k].label));
  }
  body += "set title " + gnuplot_quote(title) + "\n";
  body += "set xlabel " + gnuplot_quote(x_label) + "\n";
  body += "set ylabel 'fraction of images'\n";
  body += fmt::format("set xrange [0:{:.9g}]\nset yrange [0:1.02]\n", x_max);
  body += "set grid\nset key bottom right\n" + plot + "\n";
  return detail::render_with_gnuplot(body, stem, options);
}

PlotFiles plot_beta_sweep(const std::vector<std::pair<double, EvalSummary>>& runs,
                          const std::string& title, const std::filesystem::path& stem,
                          const PlotOptions& options, const std::string& unit) {
  std::vector<std::pair<double, EvalSummary>> sorted = runs;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> position, rotation;
  for (const auto& [beta, s] : sorted) {
    if (!(beta > 0) || !std::isfinite(beta)) continue;
    if (std::isfinite(s.median_position_m)) position.push_back({beta, s.median_position_m});
    if (std::isfinite(s.median_rotation_deg)) rotation.push_back({beta, s.median_rotation_deg});
  }
  if (position.empty() && rotation.empty()) {
    throw std::invalid_argument("plot_beta_sweep: no run with a positive beta and a finite median");
  }
  std::string body = data_block("position", position) + data_block("rotation", rotation);
  body += "set title " + gnuplot_quote(title) + "\n";
  body += "set logscale x\nset xlabel 'beta'\n";
  body += "set ylabel " + gnuplot_quote("median position error (" + unit + ")") + "\nset y2label 'median rotation error (deg)'\n";
  body += "set ytics nomirror\nset y2tics\nset yrange [0:*]\nset y2range [0:*]\nset grid\n";
  body += "set offsets 0, 0, graph 0.08, 0\nset key below\n";  // headroom over the top point
  // Pad the x range by a factor so the end points are not on the frame (log axis).
  const double lo = std::min(position.empty() ? rotation.front()[0] : position.front()[0],
                             rotation.empty() ? position.front()[0] : rotation.front()[0]);
  const double hi = std::max(position.empty() ? rotation.back()[0] : position.back()[0],
                             rotation.empty() ? position.back()[0] : rotation.back()[0]);
  body += fmt::format("set xrange [{:.9g}:{:.9g}]\n", lo / 1.3, hi * 1.3);
  std::string plot = "plot ";
  if (!position.empty()) {
    plot += "$position using 1:2 with linespoints pt 7 " + line_style(0) +
            " axes x1y1 title " + gnuplot_quote("median position error (" + unit + ")");
  }
  if (!rotation.empty()) {
    plot += std::string(position.empty() ? "" : ", ") + "$rotation using 1:2 with linespoints pt 5 " +
            line_style(1) + " axes x1y2 title 'median rotation error (deg)'";
  }
  body += plot + "\n";
  return detail::render_with_gnuplot(body, stem, options);
}

PlotFiles plot_training_curves(const TrainingLog& log, const std::string& title,
                               const std::filesystem::path& stem, const PlotOptions& options) {
  std::vector<const TrainingLog::Series*> losses, weights;
  for (const auto& s : log.series) {
    if (s.points.empty()) continue;
    (s.name == "s_x" || s.name == "s_q" ? weights : losses).push_back(&s);
  }
  if (losses.empty() && weights.empty()) {
    throw std::invalid_argument("plot_training_curves: the log has no values to plot");
  }
  std::string body;
  for (std::size_t i = 0; i < log.series.size(); ++i) {
    std::vector<std::vector<double>> rows;
    for (const auto& [it, v] : log.series[i].points) rows.push_back({it, v});
    if (!rows.empty()) body += data_block(log.series[i].name, rows);
  }
  std::string stage_lines;
  for (double s : log.stage_starts) {
    stage_lines += fmt::format(
        "set arrow from {:.9g}, graph 0 to {:.9g}, graph 1 nohead dt 2 lc rgb 'gray40'\n", s, s);
  }
  auto panel = [&](const std::vector<const TrainingLog::Series*>& panel_series,
                   const std::string& y_label) {
    std::string p = "set xlabel 'iteration'\nset ylabel " + gnuplot_quote(y_label) + "\n";
    p += "set grid\nset key top right\n" + stage_lines + "plot ";
    for (std::size_t k = 0; k < panel_series.size(); ++k) {
      p += fmt::format("{}${} using 1:2 with lines {} title {}", k == 0 ? "" : ", ",
                       panel_series[k]->name, line_style(k), gnuplot_quote(panel_series[k]->name));
    }
    return p + "\n";
  };
  if (!losses.empty() && !weights.empty()) {
    body += "set multiplot layout 2,1 title " + gnuplot_quote(title) + "\n";
    body += panel(losses, "loss");
    body += panel(weights, "learned log-variance (s_x, s_q)");
    body += "unset multiplot\n";
  } else {
    body += "set title " + gnuplot_quote(title) + "\n";
    body += losses.empty() ? panel(weights, "learned log-variance (s_x, s_q)")
                           : panel(losses, "loss");
  }
  return detail::render_with_gnuplot(body, stem, options);
}

PlotFiles plot_error_directions(const std::vector<PoseResult>& results, const std::string& title,
                                const std::string& units, const std::filesystem::path& stem,
                                const PlotOptions& options) {
  std::vector<std::vector<double>> sideways, vertical;
  for (const PoseResult& r : results) {
    if (!r.localized) continue;
    const ErrorDirections d = error_directions(r);
    sideways.push_back({d.position[0], d.rotation_deg[1]});
    vertical.push_back({d.position[1], d.rotation_deg[0]});
  }
  if (sideways.empty()) throw std::invalid_argument("plot_error_directions: no localized result");
  const ErrorCorrelations c = error_correlations(results);
  const auto r_text = [](double r) { return std::isnan(r) ? std::string("n/a") : fmt::format("{:.2f}", r); };
  std::string body = data_block("sideways", sideways) + data_block("vertical", vertical);
  body += "set multiplot layout 1,2 title " + gnuplot_quote(title) + "\n";
  const auto panel = [&](const std::string& block, const std::string& x, const std::string& y, double r, std::size_t k) {
    return "set title " + gnuplot_quote("Pearson r = " + r_text(r)) + "\nset xlabel " +
           gnuplot_quote(x + " (" + units + ")") + "\nset ylabel " + gnuplot_quote(y + " (deg)") +
           "\nset grid\nset xzeroaxis\nset yzeroaxis\nplot $" + block + " using 1:2 with points pt 7 ps 0.6 lc rgb '" +
           colour(k) + "' notitle\n";
  };
  body += panel("sideways", "position error to the right", "yaw (about the camera's y axis)", c.right_yaw, 0);
  body += panel("vertical", "position error downwards", "pitch (about the camera's x axis)", c.down_pitch, 1);
  body += "unset multiplot\n";
  PlotOptions wide = options;
  wide.width = std::max(options.width, 1100);
  wide.height = std::min(options.height, 500);
  return detail::render_with_gnuplot(body, stem, wide);
}

PlotFiles plot_errors_against_length(const std::vector<LengthSeries>& series, const std::string& title,
                                     const std::string& units, const std::filesystem::path& stem,
                                     const PlotOptions& options) {
  // rows[panel][series]: (iterations, error) sorted by iterations.
  const std::array<double LengthPoint::*, 3> fields = {&LengthPoint::position, &LengthPoint::rotation_deg,
                                                       &LengthPoint::reprojection_px};
  std::array<std::vector<std::vector<std::vector<double>>>, 3> rows;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (std::size_t panel = 0; panel < 3; ++panel) {
    for (const LengthSeries& s : series) {
      std::vector<LengthPoint> points = s.points;
      std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.iterations < b.iterations; });
      std::vector<std::vector<double>> kept;
      for (const LengthPoint& p : points) {
        if (!(p.iterations > 0) || !std::isfinite(p.iterations) || !std::isfinite(p.*fields[panel])) continue;
        kept.push_back({p.iterations, p.*fields[panel]});
        lo = std::min(lo, p.iterations);
        hi = std::max(hi, p.iterations);
      }
      rows[panel].push_back(kept);
    }
  }
  if (!(hi > 0)) {
    throw std::invalid_argument("plot_errors_against_length: no point with positive iterations and a finite error");
  }
  const std::array<std::string, 3> names = {"position", "rotation", "reprojection"};
  const std::array<std::string, 3> y_labels = {"median position error (" + units + ")", "median rotation error (deg)",
                                               "median reprojection error (px)"};
  std::string body;
  for (std::size_t panel = 0; panel < 3; ++panel) {
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (!rows[panel][k].empty()) body += data_block(names[panel] + std::to_string(k), rows[panel][k]);
    }
  }
  body += "set multiplot layout 1,3 title " + gnuplot_quote(title) + "\n";
  for (std::size_t panel = 0; panel < 3; ++panel) {
    body += "set logscale x\nset xlabel 'iterations'\nset ylabel " + gnuplot_quote(y_labels[panel]) +
            "\nset grid\nset key below\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\n" +
            fmt::format("set xrange [{:.9g}:{:.9g}]\n", lo / 1.3, hi * 1.3);
    std::string plot;
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (rows[panel][k].empty()) continue;
      plot += fmt::format("{}${}{} using 1:2 with linespoints pt 7 {} title {}", plot.empty() ? "plot " : ", ",
                          names[panel], k, line_style(k), gnuplot_quote(series[k].label));
    }
    // gnuplot cannot plot nothing: an empty panel draws a constant above its range and says why.
    body += plot.empty() ? "set yrange [0:1]\nset label 1 'no finite value' at graph 0.5, 0.5 center\nplot 2 notitle\n"
                           "unset label 1\n"
                         : plot + "\n";
  }
  body += "unset multiplot\n";
  PlotOptions wide = options;
  wide.width = std::max(options.width, 1500);
  wide.height = std::min(options.height, 520);
  return detail::render_with_gnuplot(body, stem, wide);
}

}  // namespace geomloss::evaluation
