// The shortcuts of the NVM reader against the plain paths they replace, on random NVM files,
// every prefix of a file, random byte edits and real files:
// - the streaming pass of `geomloss inspect FILE.nvm` (compute_nvm_statistics) against
//   compute_statistics(read_nvm_model(...).scene): the same files accepted with equal
//   numbers, bit for bit, and the same FormatError (path, line, message) for the others;
// - the one-pass fast path for point lines against field-by-field parsing
//   (set_nvm_point_fast_path(false)): the same models to the last bit, or the same error.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene_statistics.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

using Outcome = testing::StatisticsOutcome;
using testing::describe;

Outcome via_scene(const std::string& text, std::size_t index = 0) {
  Outcome o;
  try {
    std::istringstream in(text, std::ios::binary);
    NvmFile file = read_nvm(in, "mem/model.nvm");
    if (index >= file.models.size()) {
      throw FormatError("mem/model.nvm", "has " + std::to_string(file.models.size()) + " models; model " +
                                             std::to_string(index) + " was asked for");
    }
    o.stats = compute_statistics(file.models[index].scene);
    o.ok = true;
  } catch (const FormatError& e) {
    o.error = describe(e);
  }
  return o;
}

Outcome via_stream(const std::string& text, std::size_t index = 0) {
  Outcome o;
  try {
    std::istringstream in(text, std::ios::binary);
    o.stats = compute_nvm_statistics(in, "mem/model.nvm", index);
    o.ok = true;
  } catch (const FormatError& e) {
    o.error = describe(e);
  }
  return o;
}

void expect_same(const Outcome& a, const Outcome& b, const std::string& what) {
  testing::expect_same_outcome(a, b, what);
}

// A random NVM file: `models` models, random rotations and centres, tracks of 1-4 cameras
// (repeats allowed, as NVM allows), some cameras seeing nothing.
// `precision`: significant digits of the numbers (VisualSFM writes about 6 for measurements).
std::string random_nvm(unsigned seed, int models = 1, int precision = 17) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::ostringstream out;
  out.precision(precision);
  out << "NVM_V3\n\n";
  for (int m = 0; m < models; ++m) {
    const int cameras = 3 + static_cast<int>(rng() % 12);
    out << cameras << "\n";
    for (int c = 0; c < cameras; ++c) {
      out << "img " << m << "/" << c << ".jpg\t" << 400 + 100 * (u(rng) + 1) << " " << u(rng) << " " << u(rng) << " "
          << u(rng) << " " << u(rng) << " " << 10 * u(rng) << " " << 10 * u(rng) << " " << 10 * u(rng) << " "
          << 0.01 * u(rng) << " 0\n";
    }
    const int points = static_cast<int>(rng() % 40);
    out << "\n" << points << "\n";
    for (int p = 0; p < points; ++p) {
      const int n = 1 + static_cast<int>(rng() % 4);
      out << 5 * u(rng) << " " << 5 * u(rng) << " " << 5 * u(rng) << " " << rng() % 256 << " " << rng() % 256 << " "
          << rng() % 256 << " " << n;
      for (int k = 0; k < n; ++k) {
        out << " " << rng() % cameras << " " << rng() % 1000 << " " << 300 * u(rng) << " " << 200 * u(rng);
      }
      out << "\n";
    }
  }
  if (seed % 2 == 0) out << "0\n#ply\n1 0\n";
  return out.str();
}

TEST(sfm_nvm_statistics, StreamingEqualsTheScenePathOnValidFiles) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const int models = 1 + static_cast<int>(seed % 3);
    const std::string text = random_nvm(seed, models);
    for (int index = 0; index <= models; ++index) {  // models: no such model
      const Outcome a = via_scene(text, static_cast<std::size_t>(index));
      if (index < models) {
        ASSERT_TRUE(a.ok) << a.error;
      }
      expect_same(a, via_stream(text, static_cast<std::size_t>(index)),
                  "seed " + std::to_string(seed) + " model " + std::to_string(index));
    }
  }
}

TEST(sfm_nvm_statistics, HandCountedValues) {
  // Camera 0 at centre (1, 2, 3), camera 1 at (0, 0, -5); point 1 seen by both cameras,
  // point 2 by camera 1: observations 3 (1 and 2 per image).
  const std::string text =
      "NVM_V3\n\n2\n"
      "a.jpg 500 1 0 0 0 1 2 3 0.1 0\n"
      "dir/b.jpg 600 0.70710678118654757 0 0.70710678118654757 0 0 0 -5 -0.2 0\n"
      "\n2\n"
      "0.5 0.25 1 10 20 30 2 0 7 12.5 -3.25 1 9 -1 2\n"
      "-1 0 4 255 0 1 1 1 3 100 50\n";
  const Outcome o = via_stream(text);
  ASSERT_TRUE(o.ok) << o.error;
  EXPECT_EQ(o.stats.cameras, 2u);
  EXPECT_EQ(o.stats.images, 2u);
  EXPECT_EQ(o.stats.registered_images, 2u);
  EXPECT_EQ(o.stats.points, 2u);
  EXPECT_EQ(o.stats.observations, 3u);
  EXPECT_EQ(o.stats.mean_track_length, 1.5);
  EXPECT_EQ(o.stats.mean_observations_per_image, 1.5);
  EXPECT_EQ(o.stats.mean_reprojection_error, 0.0);  // NVM has no errors
  EXPECT_EQ(o.stats.min_visible_per_image, 1u);
  EXPECT_EQ(o.stats.median_visible_per_image, 1.5);
  EXPECT_EQ(o.stats.max_visible_per_image, 2u);
  EXPECT_EQ(o.stats.point_extent.min, Eigen::Vector3d(-1, 0, 1));
  EXPECT_EQ(o.stats.point_extent.max, Eigen::Vector3d(0.5, 0.25, 4));
  EXPECT_NEAR(o.stats.centre_extent.min.z(), -5, 1e-12);
  EXPECT_NEAR(o.stats.centre_extent.max.y(), 2, 1e-12);
}

TEST(sfm_nvm_statistics, EveryPrefixGivesTheSameOutcome) {
  const std::string text = random_nvm(2, 2);
  for (std::size_t n = 0; n <= text.size(); ++n) {
    const std::string prefix = text.substr(0, n);
    expect_same(via_scene(prefix), via_stream(prefix), "prefix of " + std::to_string(n) + " bytes");
  }
}

TEST(sfm_nvm_statistics, RandomEditsGiveTheSameOutcome) {
  std::mt19937 rng(11);
  const char alphabet[] = "0123456789 .-e\n\tx#";
  std::size_t rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = random_nvm(1 + trial % 7, 1 + trial % 2);
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: text.erase(at, 1 + rng() % 8); break;
        default: text.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]); break;
      }
    }
    const Outcome a = via_scene(text);
    rejected += a.ok ? 0 : 1;
    expect_same(a, via_stream(text), "trial " + std::to_string(trial));
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(rejected, 300u);  // the edits do reach the error paths
}

// read_nvm with and without the point-line fast path: the whole file, or its error.
std::string read_all(const std::string& text, bool fast_path) {
  struct Restore {  // the fast path back on, whatever leaves this function
    ~Restore() { set_nvm_point_fast_path(true); }
  } restore;
  set_nvm_point_fast_path(fast_path);
  std::string out;
  try {
    std::istringstream in(text, std::ios::binary);
    const NvmFile file = read_nvm(in, "mem/model.nvm");
    for (const NvmModel& m : file.models) {
      const auto bytes = testing::write_model_bytes(m.scene, ColmapFormat::kBinary);
      out += bytes.cameras + bytes.images + bytes.points3D;
      for (const auto& [id, features] : m.feature_indices) {
        for (const std::uint64_t f : features) out += std::to_string(f) + ",";
      }
      out += "|";
    }
  } catch (const FormatError& e) {
    out = "error " + describe(e);
  }
  return out;
}

TEST(sfm_nvm_statistics, PointFastPathReadsAsFieldByField) {
  std::mt19937 rng(12);
  const char alphabet[] = "0123456789 .-+e\n\tx";
  std::size_t rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // Mostly short numbers, which the fast path takes; 17 digits often exceed 2^53.
    std::string text = random_nvm(100 + trial % 11, 1 + trial % 2, trial % 3 == 0 ? 17 : 1 + trial % 9);
    if (trial % 10 != 0) {  // every tenth file unedited
      for (int e = 0, edits = 1 + static_cast<int>(rng() % 3); e < edits; ++e) {
        const std::size_t at = rng() % text.size();
        if (rng() % 2) {
          text[at] = alphabet[rng() % (sizeof alphabet - 1)];
        } else {
          text.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
        }
      }
    }
    const std::string slow = read_all(text, false);
    rejected += slow.rfind("error ", 0) == 0 ? 1 : 0;
    ASSERT_EQ(read_all(text, true), slow) << "trial " << trial << ":\n" << text;
  }
  EXPECT_GT(rejected, 300u);
  EXPECT_LT(rejected, 2900u);
}

TEST(sfm_nvm_statistics, RealFiles) {
  const std::filesystem::path root = testing::realdata();
  if (root.empty()) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data test skipped";
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".nvm") continue;
    const Scene scene = read_nvm_model(entry.path()).scene;
    Outcome a{true, compute_statistics(scene), ""};
    Outcome b{true, compute_nvm_statistics(entry.path()), ""};
    expect_same(a, b, entry.path().string());
    ++files;
  }
  EXPECT_GE(files, 1u);
}

}  // namespace
}  // namespace geomloss::sfm
