// VisualSFM NVM (nvm_io.h): the input is the file, read twice (default options, then
// NvmMeasurementOrigin::kTopLeft with image sizes for "a.jpg" and "b.jpg", so both principal
// point paths run), and once more by the streaming statistics of `geomloss inspect`
// (compute_nvm_statistics), which must accept exactly the files read_nvm accepts (with the
// same error) and agree with compute_statistics on the first model, with and without the
// point-line fast path (else the target traps).
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_common.h"
#include "geomloss/sfm/nvm_io.h"
#include "same_statistics.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  const std::string_view bytes = fuzz::as_view(data, size);
  std::optional<sfm::SceneStatistics> expected;
  std::string expected_error;
  try {
    auto in = fuzz::as_stream(bytes);
    const sfm::NvmFile file = sfm::read_nvm(in, "fuzz.nvm");
    (void)file.largest_model();
    if (!file.models.empty()) expected = sfm::compute_statistics(file.models[0].scene);
  } catch (const sfm::FormatError& e) {
    expected_error = std::to_string(e.position()) + e.what();
  }
  try {
    auto in = fuzz::as_stream(bytes);
    const sfm::SceneStatistics streamed = sfm::compute_nvm_statistics(in, "fuzz.nvm");
    if (!expected || !fuzz::same_statistics(*expected, streamed)) __builtin_trap();
  } catch (const sfm::FormatError& e) {
    // Either read_nvm failed the same way, or the file has no model (then it is not an error
    // for read_nvm, but it is for the statistics of model 0).
    if (expected) __builtin_trap();
    if (!expected_error.empty() && expected_error != std::to_string(e.position()) + e.what()) __builtin_trap();
  }
  // Point lines field by field only: the fast path must read every file alike (equal
  // statistics, or the same error).
  {
    std::optional<sfm::SceneStatistics> fast, slow;
    std::string fast_error, slow_error;
    for (const bool fast_path : {true, false}) {
      sfm::set_nvm_point_fast_path(fast_path);
      try {
        auto in = fuzz::as_stream(bytes);
        (fast_path ? fast : slow) = sfm::compute_nvm_statistics(in, "fuzz.nvm");
      } catch (const sfm::FormatError& e) {
        (fast_path ? fast_error : slow_error) = std::to_string(e.position()) + e.what();
      }
    }
    sfm::set_nvm_point_fast_path(true);
    if (fast.has_value() != slow.has_value() || fast_error != slow_error) __builtin_trap();
    if (fast && !fuzz::same_statistics(*fast, *slow)) __builtin_trap();
  }
  try {
    sfm::NvmReadOptions options;
    options.measurement_origin = sfm::NvmMeasurementOrigin::kTopLeft;
    options.image_sizes["a.jpg"] = {640, 480};
    options.image_sizes["b.jpg"] = {1, 1};
    auto in = fuzz::as_stream(bytes);
    (void)sfm::read_nvm(in, "fuzz.nvm", options);
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
