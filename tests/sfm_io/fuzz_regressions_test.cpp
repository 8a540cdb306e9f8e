// Inputs found by the libFuzzer targets (fuzz/, scripts/run-fuzzers.sh), minimised, that once
// made a reader fail with something other than FormatError. Each is fed to the reader it
// broke, which must now throw FormatError.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "geomloss/sfm/dataset.h"
#include "geomloss/sfm/errors.h"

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
      (void)geomloss::sfm::read_dataset_metadata(file.path());
      ADD_FAILURE() << "no exception for " << text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.path(), file.path().string()) << text;
      EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
