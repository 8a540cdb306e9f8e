#include "geomloss/experiments/weighting_check.h"

#include <cmath>
#include <fstream>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "geomloss/sfm/errors.h"

namespace geomloss::experiments {

bool WeightingCheck::settled() const {
  return std::abs(s_x - log_loss_x) <= kTolerance && std::abs(s_q - log_loss_q) <= kTolerance;
}

WeightingCheck check_learned_weighting(const std::filesystem::path& log_jsonl) {
  std::ifstream in(log_jsonl);
  if (!in) throw sfm::FormatError(log_jsonl.string(), "cannot open the training log");
  struct Line {
    double s_x, s_q, loss_x, loss_q;
  };
  std::vector<Line> lines;
  std::string text;
  while (std::getline(in, text)) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.contains("s_x") || !j.contains("s_q")) continue;
    lines.push_back({j["s_x"].get<double>(), j["s_q"].get<double>(), j.at("loss_x").get<double>(),
                     j.at("loss_q").get<double>()});
  }
  if (lines.empty()) throw sfm::FormatError(log_jsonl.string(), "no log line of a learned-weighting stage (s_x, s_q)");
  const std::size_t tail = std::max<std::size_t>(1, lines.size() / 10);
  WeightingCheck w;
  w.lines = tail;
  double loss_x = 0, loss_q = 0;
  for (std::size_t i = lines.size() - tail; i < lines.size(); ++i) {
    w.s_x += lines[i].s_x / tail;
    w.s_q += lines[i].s_q / tail;
    loss_x += lines[i].loss_x / tail;
    loss_q += lines[i].loss_q / tail;
  }
  w.log_loss_x = std::log(loss_x);
  w.log_loss_q = std::log(loss_q);
  return w;
}

std::string describe(const WeightingCheck& w) {
  return fmt::format("over the last {} log lines s_x = {:.2f} against log L_x = {:.2f}, s_q = {:.2f} against "
                     "log L_q = {:.2f}: {}",
                     w.lines, w.s_x, w.log_loss_x, w.s_q, w.log_loss_q,
                     w.settled() ? fmt::format("settled (both within {:g})", WeightingCheck::kTolerance)
                                 : fmt::format("NOT settled (a difference above {:g})", WeightingCheck::kTolerance));
}

}  // namespace geomloss::experiments
