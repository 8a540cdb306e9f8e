// Inputs found by the libFuzzer targets (fuzz/, scripts/run-fuzzers.sh), minimised, that once
// made a reader fail with something other than FormatError. Each is fed to the reader it
// broke, which must now throw FormatError.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <cstring>
#include <sstream>

#include "geomloss/datasets/cambridge.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene_statistics.h"

namespace {

using geomloss::sfm::FormatError;
namespace fs = std::filesystem;

// A file under the test's temporary folder holding `bytes`; removed by the destructor.
class TempFile {
 public:
  explicit TempFile(const std::string& bytes)
      : path_(fs::temp_directory_path() /
              ("sfm_fuzz_regressions_" + std::to_string(::getpid()) + "_" +
               std::to_string(counter_++) + ".dat")) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

// dataset_metadata_fuzzer, crash-d883d822...: nlohmann::json::parse throws out_of_range.406
// (not parse_error) for a number beyond double's range, which escaped read_dataset_metadata
// as nlohmann::json::out_of_range. Minimised to the document "1E555".
TEST(sfm_fuzz_regressions, DatasetMetadataNumberOverflowIsFormatError) {
  for (const std::string& text : {std::string("1E555"), std::string("{\"geomloss_dataset\": 1e999}"),
                                 std::string("{\"frame_offset\": [-1e400, 0, 0]}")}) {
    const TempFile file(text);
    try {
      (void)geomloss::datasets::read_dataset_metadata(file.path());
      ADD_FAILURE() << "no exception for " << text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.path(), file.path().string()) << text;
      EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
    }
  }
}

// colmap_binary_fuzzer, crash-d7ae8269...: an image quaternion of subnormal components
// passed the "not zero" check, but |q|^2 underflows to 0, so Image::centre() threw
// std::invalid_argument out of compute_statistics (`geomloss inspect`) and the streaming
// statistics. A q whose |q|^2 underflows or overflows is now a FormatError at its offset in
// every reader that takes a quaternion.
TEST(sfm_fuzz_regressions, QuaternionThatCannotBeNormalisedIsFormatError) {
  using namespace geomloss::sfm;
  for (const double w : {1e-200, 4.9e-324, 1e200, -1e160}) {
    // images.bin with one image, q = (w, 0, 0, 0), no observations; q starts at byte 12.
    std::string images(8, '\0');
    images[0] = 1;
    auto put = [&images](const void* v, std::size_t n) {
      images.append(static_cast<const char*>(v), n);  // little-endian hosts (as the readers' tests)
    };
    const std::uint32_t id = 1, camera = 1;
    const double q[4] = {w, 0, 0, 0}, t[3] = {0, 0, 0};
    const std::uint64_t no_points = 0;
    put(&id, 4);
    put(q, sizeof q);
    put(t, sizeof t);
    put(&camera, 4);
    images += std::string("a.png") + '\0';
    put(&no_points, 8);
    Scene scene;
    std::istringstream in(images);
    try {
      read_colmap_images_binary(in, "images.bin", scene);
      ADD_FAILURE() << "no exception for w = " << w;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.position(), 12u) << e.what();
      EXPECT_NE(std::string(e.what()).find("too small or too large to normalise"), std::string::npos)
          << e.what();
    }
    char number[32];
    std::snprintf(number, sizeof number, "%.17g", w);
    std::istringstream text("1 " + std::string(number) + " 0 0 0 0 0 0 1 a.png\n\n");
    try {
      read_colmap_images_text(text, "images.txt", scene);
      ADD_FAILURE() << "no exception for w = " << w;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.position(), 1u) << e.what();
    }
    std::istringstream nvm("NVM_V3\n1\na.jpg 500 " + std::string(number) + " 0 0 0 0 0 0 0 0\n0\n");
    try {
      (void)read_nvm(nvm, "a.nvm");
      ADD_FAILURE() << "no exception for w = " << w;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.position(), 3u) << e.what();
    }
    const TempFile labels("Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n"
                          "seq1/frame00001.png 0 0 0 " + std::string(number) + " 0 0 0\n");
    try {
      (void)geomloss::datasets::read_cambridge_labels(labels.path());
      ADD_FAILURE() << "no exception for w = " << w;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.position(), 4u) << e.what();
    }
  }
}

}  // namespace
