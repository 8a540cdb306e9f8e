#include "geomloss/experiments/run_length.h"

#include <string>

#include <nlohmann/json.hpp>

#include "geomloss/sfm/errors.h"
#include "geomloss/util/text_files.h"

namespace geomloss::experiments {

std::int64_t iterations_run(const std::filesystem::path& run_dir) {
  const std::filesystem::path file = run_dir / "summary.json";
  if (!std::filesystem::is_regular_file(file)) {
    throw sfm::FormatError(file.string(), "cannot open the training run's summary");
  }
  const nlohmann::json summary = nlohmann::json::parse(util::read_text(file), nullptr, false);
  if (summary.is_discarded() || !summary.is_object()) throw sfm::FormatError(file.string(), "expected a JSON object");
  const auto stages = summary.find("stages");
  if (stages == summary.end() || !stages->is_array() || stages->empty()) {
    throw sfm::FormatError(file.string(), "expected a non-empty array 'stages'");
  }
  std::int64_t total = 0;
  for (std::size_t i = 0; i < stages->size(); ++i) {
    const nlohmann::json& stage = (*stages)[i];
    const auto n = stage.is_object() ? stage.find("iterations") : stage.end();
    if (n == stage.end() || !n->is_number_integer() || n->get<std::int64_t>() < 0) {
      throw sfm::FormatError(file.string(), "stages[" + std::to_string(i) + "].iterations: expected a non-negative integer");
    }
    total += n->get<std::int64_t>();
  }
  return total;
}

}  // namespace geomloss::experiments
