// VisualSFM NVM (nvm_io.h): the input is the file, read twice (default options, then
// NvmMeasurementOrigin::kTopLeft with image sizes for "a.jpg" and "b.jpg", so both principal
// point paths run).
#include <cstdint>

#include "fuzz_common.h"
#include "geomloss/sfm/nvm_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  const std::string_view bytes = fuzz::as_view(data, size);
  try {
    auto in = fuzz::as_stream(bytes);
    const sfm::NvmFile file = sfm::read_nvm(in, "fuzz.nvm");
    (void)file.largest_model();
  } catch (const sfm::FormatError&) {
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
