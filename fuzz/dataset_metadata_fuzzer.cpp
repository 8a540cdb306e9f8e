// Dataset directory files (dataset.h). These readers take paths only, so the input is
// written to /tmp/geomloss-fuzz-<pid>.dat and removed after each input (libFuzzer leaves
// through _Exit, so atexit would not run; a crashing input leaves its file behind).
// Byte 0 % 2 selects: 0 metadata.json (read_dataset_metadata), 1 a test list
// (split_from_test_list against a scene of images "a.png", "b.png", "seq1/c d.png").
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "fuzz_common.h"
#include "geomloss/datasets/dataset.h"

namespace {

const std::string& temp_path() {
  static const std::string path = "/tmp/geomloss-fuzz-" + std::to_string(::getpid()) + ".dat";
  return path;
}

void write_file(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();  // the harness, not the reader, failed
}

const geomloss::sfm::Scene& list_scene() {
  static const geomloss::sfm::Scene scene = [] {
    geomloss::sfm::Scene s;
    const char* names[] = {"a.png", "b.png", "seq1/c d.png"};
    geomloss::sfm::image_t id = 1;
    for (const char* name : names) {
      geomloss::sfm::Image image;
      image.id = id;
      image.name = name;
      image.camera_id = 1;
      s.images.emplace(id++, image);
    }
    return s;
  }();
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 2, &mode, &bytes)) return 0;
  write_file(temp_path(), bytes);
  try {
    if (mode == 0) {
      (void)datasets::read_dataset_metadata(temp_path());
    } else {
      (void)datasets::split_from_test_list(list_scene(), temp_path());
    }
  } catch (const sfm::FormatError&) {
  }
  std::remove(temp_path().c_str());
  return 0;
}
