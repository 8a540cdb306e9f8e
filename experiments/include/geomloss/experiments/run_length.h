// How long a training run trained: what an equal-budget control ("iterations_of" in a plan)
// and the errors-against-length figure read from a finished run.
#pragma once

#include <cstdint>
#include <filesystem>

namespace geomloss::experiments {

// The iterations the run in `run_dir` took, summed over the stages of its summary.json (a stage
// run until converged stops before its cap). sfm::FormatError naming the file when it cannot be
// read, is not JSON, or has no "stages" each with a non-negative integer "iterations".
std::int64_t iterations_run(const std::filesystem::path& run_dir);

}  // namespace geomloss::experiments
