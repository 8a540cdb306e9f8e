// Bundler bundle.out + list.txt (bundler_io.h). The input is split at the first "\n#LIST\n":
// before it bundle.out, after it list.txt (read with read_bundler(bundle, list) and alone
// with read_bundler_list). Without the marker the whole input is bundle.out, its images named
// by index (read_bundler with an empty names vector, which throws no invalid_argument).
#include <cstdint>

#include "fuzz_common.h"
#include "geomloss/sfm/bundler_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  bool has_list = false;
  const auto [bundle_bytes, list_bytes] =
      fuzz::split_at(fuzz::as_view(data, size), "\n#LIST\n", &has_list);
  sfm::BundlerReadOptions options;
  options.image_sizes["a.jpg"] = {640, 480};
  options.image_sizes["0"] = {3, 2};
  try {
    auto bundle = fuzz::as_stream(bundle_bytes);
    if (has_list) {
      auto list = fuzz::as_stream(list_bytes);
      (void)sfm::read_bundler(bundle, "bundle.out", list, "list.txt", options);
    } else {
      (void)sfm::read_bundler(bundle, "bundle.out", std::vector<std::string>{}, options);
    }
  } catch (const sfm::FormatError&) {
  }
  if (has_list) {
    try {
      auto list = fuzz::as_stream(list_bytes);
      (void)sfm::read_bundler_list(list, "list.txt");
    } catch (const sfm::FormatError&) {
    }
  }
  return 0;
}
