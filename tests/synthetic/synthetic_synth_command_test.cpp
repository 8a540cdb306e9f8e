// `geomloss synth` end to end: runs the built binary (GEOMLOSS_BINARY, from CMake's
// $<TARGET_FILE:geomloss>): the same seed gives the same bytes in every file whatever
// --threads (and another seed does not); `geomloss inspect DIR/model` reads the written
// model and prints sane counts and a zero reprojection error, `geomloss import --format colmap`
// takes it; the progress lines, the
// refusal of a taken folder and the switches reach the output.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/testing/files.h"

#ifndef GEOMLOSS_BINARY
#error "GEOMLOSS_BINARY must name the geomloss executable"
#endif

namespace sfm = geomloss::sfm;
namespace datasets = geomloss::datasets;
namespace fs = std::filesystem;

namespace {

using geomloss::testing::TempDir;

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int exit_code = -1;
  std::string out, err;
};

// Runs `geomloss ARGS` (ARGS already quoted where needed) with stdout and stderr to files.
Result run(const std::string& args, const fs::path& tmp) {
  const fs::path out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  const std::string cmd =
      std::string("'") + GEOMLOSS_BINARY + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  return r;
}

// Every regular file under dir, by relative path, with its bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).generic_string()] = read_bytes(e.path());
  }
  return files;
}

std::string small_street(const fs::path& out, int seed, int threads) {
  return "synth --preset street --out '" + out.string() + "' --seed " + std::to_string(seed) +
         " --train 10 --test 5 --width 96 --height 72 --texel-scale 0.3 --points 6000 --preview --threads " +
         std::to_string(threads);
}

TEST(SynthCommand, SameSeedSameBytesWhateverTheThreads) {
  TempDir tmp("determinism");
  std::map<std::string, std::string> first;
  for (const int threads : {1, 2, 3}) {
    const fs::path dir = tmp.path() / ("t" + std::to_string(threads));
    const Result r = run(small_street(dir, 5, threads), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto files = tree(dir);
    if (threads == 1) {
      // 15 images, preview, three model files, two lists, metadata.
      EXPECT_EQ(files.size(), 15u + 1 + 3 + 2 + 1);
      first = files;
      continue;
    }
    ASSERT_EQ(files.size(), first.size());
    for (const auto& [name, bytes] : first) {
      ASSERT_EQ(files.count(name), 1u) << name;
      EXPECT_TRUE(bytes == files.at(name)) << name << " differs between --threads 1 and --threads " << threads;
    }
  }
  // Another seed changes the images and the model (the comparison can fail).
  const fs::path other = tmp.path() / "other";
  const Result r = run(small_street(other, 6, 2), tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto files = tree(other);
  std::size_t differ = 0;
  for (const auto& [name, bytes] : first) differ += files.count(name) == 0 || files.at(name) != bytes;
  EXPECT_GE(differ, 15u);
}

TEST(SynthCommand, InspectReadsTheModel) {
  TempDir tmp("inspect");
  const fs::path dir = tmp.path() / "ds";
  Result r = run(small_street(dir, 2, 0), tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Progress on stderr: not a terminal here, so whole lines, the last with the total time.
  EXPECT_NE(r.err.find("synth: building the street scene"), std::string::npos) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("synth: rendered [0-9]+/15 images \\(([0-9.]+|--) img/s, ETA ")))
      << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("synth: rendered 15 images in [0-9.]+ s"))) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_NE(r.out.find("images 15 (train 10, test 5)"), std::string::npos) << r.out;

  const datasets::DatasetMetadata m = datasets::read_dataset_metadata(dir / "metadata.json");
  EXPECT_EQ(m.source_format, geomloss::datasets::SourceFormat::kSynthetic);
  EXPECT_EQ(m.units, "metres");
  EXPECT_EQ(m.notes.at("preset"), "street");
  EXPECT_EQ(m.notes.at("seed"), "2");
  EXPECT_EQ(m.notes.at("size"), "96x72");
  EXPECT_EQ(m.notes.at("nuisances"), "lighting, noise, motion blur, occluders");
  // The street's own lens when --hfov is not given: 80 deg across (fx = (W / 2) / tan(40 deg)).
  EXPECT_NEAR(datasets::read_dataset(dir).scene.cameras.at(1).params.at(0), 48 / std::tan(40 * M_PI / 180), 1e-9);
  EXPECT_NE(m.notes.at("generator").find(" --hfov 80 "), std::string::npos) << m.notes.at("generator");

  r = run("inspect '" + (dir / "model").string() + "'", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto line = [&](const std::string& label) {
    const std::regex re("(^|\n)" + label + ": ([^\n]*)");
    std::smatch match;
    EXPECT_TRUE(std::regex_search(r.out, match, re)) << label << " in\n" << r.out;
    return match.size() > 2 ? match[2].str() : std::string();
  };
  EXPECT_EQ(line("Cameras"), "1");
  EXPECT_EQ(line("Images"), "15");
  EXPECT_EQ(line("Registered images"), "15");
  EXPECT_EQ(line("Points"), std::to_string(m.counts.points));
  EXPECT_EQ(line("Observations"), std::to_string(m.counts.observations));
  EXPECT_EQ(line("Mean reprojection error"), "0.000000px");
  EXPECT_GT(m.counts.points, 500u);
  EXPECT_GT(m.counts.observations, 15u * 50);
  EXPECT_GT(std::stod(line("Mean track length")), 1.0);
  // Camera centres at eye height.
  const std::string centres = line("Camera centre extent");
  std::smatch z;
  ASSERT_TRUE(std::regex_search(centres, z, std::regex("z \\[([-0-9.]+), ([-0-9.]+)\\]"))) << centres;
  EXPECT_GT(std::stod(z[1].str()), 1.4);
  EXPECT_LT(std::stod(z[2].str()), 1.8);

  // The model imports through `geomloss import --format colmap`, which finds DIR/images.
  r = run("import --format colmap --input '" + (dir / "model").string() + "' --out '" + (tmp.path() / "imported").string() +
              "' --test-every 0",
          tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("images 15 (train 15, test 0)"), std::string::npos) << r.out;
  EXPECT_EQ(fs::path(datasets::read_dataset(tmp.path() / "imported").metadata.images_dir),
            fs::absolute(dir / "images").lexically_normal());

  // A taken folder is refused with one error line; --overwrite replaces it.
  r = run(small_street(dir, 2, 0), tmp.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("geomloss: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("already holds"), std::string::npos) << r.err;
  r = run(small_street(dir, 2, 0) + " --overwrite --quiet", tmp.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(SynthCommand, RoomWithoutNuisancesAndBadOptions) {
  TempDir tmp("room");
  const fs::path dir = tmp.path() / "ds";
  Result r = run("synth --preset room --out '" + dir.string() +
                     "' --train 6 --test 0 --width 40 --height 30 --texel-scale 0.3 --no-nuisances --quiet",
                 tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const datasets::Dataset d = datasets::read_dataset(dir);
  EXPECT_EQ(d.train.size(), 6u);
  EXPECT_EQ(d.test.size(), 0u);
  EXPECT_EQ(d.metadata.notes.at("nuisances"), "none");
  EXPECT_EQ(d.scene.cameras.at(1).width, 40u);
  EXPECT_NEAR(d.scene.cameras.at(1).params.at(0), 20 / std::tan(30 * M_PI / 180), 1e-9);  // the room's 60 deg
  EXPECT_NE(r.out.find("warning: the test split is empty"), std::string::npos);

  r = run("synth --preset mountain --out '" + (tmp.path() / "x").string() + "'", tmp.path());
  EXPECT_NE(r.exit_code, 0);
  r = run("synth --preset room --train 0 --out '" + (tmp.path() / "x").string() + "'", tmp.path());
  EXPECT_NE(r.exit_code, 0);
  r = run("synth --preset room --no-noise --no-occluders --train 2 --test 1 --width 16 --height 12 --quiet --out '" +
              (tmp.path() / "y").string() + "'",
          tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(datasets::read_dataset_metadata(tmp.path() / "y" / "metadata.json").notes.at("nuisances"),
            "lighting, motion blur");
  // --hfov overrides the preset's lens.
  r = run("synth --preset street --hfov 70 --train 2 --test 1 --width 16 --height 12 --texel-scale 0.3 --points 2000 "
          "--quiet --out '" + (tmp.path() / "z").string() + "'",
          tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(datasets::read_dataset(tmp.path() / "z").scene.cameras.at(1).params.at(0), 8 / std::tan(35 * M_PI / 180),
              1e-9);
}

}  // namespace
