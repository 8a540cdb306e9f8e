// `geomloss inspect` against the real `colmap model_analyzer` on the realdata COLMAP sets and
// on the NVM and Bundler files COLMAP exported from them; `geomloss convert` round trips.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include "geomloss/testing/command.h"

namespace {

namespace fs = std::filesystem;

using geomloss::testing::CommandResult;

CommandResult run(const std::string& command) { return geomloss::testing::run_command(command); }

// The lines of `text` that start with one of model_analyzer's labels.
std::vector<std::string> summary_lines(const std::string& text) {
  static const char* labels[] = {"Cameras:", "Images:", "Registered images:", "Points:",
                                 "Observations:", "Mean track length:",
                                 "Mean observations per image:", "Mean reprojection error:"};
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    // model_analyzer prefixes glog-style timestamps on some builds; keep what follows.
    for (const char* label : labels) {
      const auto at = line.find(label);
      if (at != std::string::npos && (at == 0 || line[at - 1] == ' ' || line[at - 1] == ']')) {
        lines.push_back(line.substr(at));
        break;
      }
    }
  }
  return lines;
}

std::string value_of_label(const std::vector<std::string>& lines, const std::string& label) {
  for (const auto& l : lines) {
    if (l.rfind(label, 0) == 0) return l.substr(label.size());
  }
  return "<missing>";
}

const char* realdata() { return std::getenv("GEOMLOSS_REALDATA"); }

bool have_colmap() { return run("command -v colmap").exit_code == 0; }

const std::vector<std::string> kColmapSets = {"colmap-sacre-coeur", "colmap-kermit", "colmap-et"};

TEST(InspectCli, AgreesWithColmapModelAnalyzer) {
  if (realdata() == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set: real-data test skipped";
  if (!have_colmap()) GTEST_SKIP() << "colmap is not on PATH: peer test skipped";
  for (const std::string& set : kColmapSets) {
    for (const char* part : {"bin", "txt"}) {
      const fs::path model = fs::path(realdata()) / set / part;
      SCOPED_TRACE(model.string());
      const CommandResult ours = run(std::string(GEOMLOSS_BINARY) + " inspect '" + model.string() + "'");
      ASSERT_EQ(ours.exit_code, 0) << ours.output;
      const CommandResult peer =
          run("QT_QPA_PLATFORM=offscreen colmap model_analyzer --path '" + model.string() + "'");
      ASSERT_EQ(peer.exit_code, 0) << peer.output;
      const auto expected = summary_lines(peer.output);
      ASSERT_EQ(expected.size(), 8u) << peer.output;
      EXPECT_EQ(summary_lines(ours.output), expected);
    }
  }
}

TEST(InspectCli, ExportedNvmAndBundlerGiveTheSameCounts) {
  if (realdata() == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set: real-data test skipped";
  for (const std::string& set : kColmapSets) {
    const fs::path root = fs::path(realdata()) / set;
    SCOPED_TRACE(set);
    const auto bin = summary_lines(run(std::string(GEOMLOSS_BINARY) + " inspect '" + (root / "bin").string() + "'").output);
    const CommandResult bundler = run(std::string(GEOMLOSS_BINARY) + " inspect '" +
                                      (root / "bundler" / "bundle.bundle.out").string() + "'");
    ASSERT_EQ(bundler.exit_code, 0) << bundler.output;
    const auto b = summary_lines(bundler.output);
    // Bundler keeps every track element: everything but the (unstored) errors agrees, and
    // the cameras, of which Bundler has one per image.
    EXPECT_EQ(value_of_label(b, "Cameras:"), value_of_label(bin, "Images:"));
    for (const char* label : {"Images:", "Registered images:", "Points:", "Observations:",
                              "Mean track length:"}) {
      EXPECT_EQ(value_of_label(b, label), value_of_label(bin, label)) << label;
    }
    const CommandResult nvm = run(std::string(GEOMLOSS_BINARY) + " inspect --nvm-origin topleft '" +
                                  (root / "model.nvm").string() + "'");
    ASSERT_EQ(nvm.exit_code, 0) << nvm.output;
    const auto n = summary_lines(nvm.output);
    // NVM keeps one measurement per (image, point): same images and points, at most as many
    // observations.
    for (const char* label : {"Images:", "Registered images:", "Points:"}) {
      EXPECT_EQ(value_of_label(n, label), value_of_label(bin, label)) << label;
    }
    EXPECT_LE(std::stoul(value_of_label(n, "Observations: ")), std::stoul(value_of_label(bin, "Observations: ")));
  }
}

TEST(InspectCli, BundlerUnregisteredCamerasAreCounted) {
  if (realdata() == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set: real-data test skipped";
  const fs::path bundle = fs::path(realdata()) / "bundler-kermit" / "bundle.out";
  const CommandResult r = run(std::string(GEOMLOSS_BINARY) + " inspect '" + bundle.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lines = summary_lines(r.output);
  EXPECT_EQ(value_of_label(lines, "Images: "), "11");
  EXPECT_EQ(value_of_label(lines, "Registered images: "), "9");
}

TEST(InspectCli, JsonHasTheSameNumbers) {
  if (realdata() == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set: real-data test skipped";
  const fs::path model = fs::path(realdata()) / "colmap-kermit" / "bin";
  const CommandResult r = run(std::string(GEOMLOSS_BINARY) + " inspect --json '" + model.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"points\": 765"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"observations\": 3209"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"format\": \"colmap\""), std::string::npos) << r.output;
}

TEST(ConvertCli, EveryInputFormatBecomesTheSameColmapModel) {
  if (realdata() == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set: real-data test skipped";
  const fs::path root = fs::path(realdata()) / "colmap-kermit";
  const fs::path out = fs::temp_directory_path() / "geomloss_convert_cli_test";
  fs::remove_all(out);
  const auto inspect = [](const fs::path& model) {
    return summary_lines(run(std::string(GEOMLOSS_BINARY) + " inspect '" + model.string() + "'").output);
  };
  const auto original = inspect(root / "bin");
  for (const char* to : {"colmap-txt", "colmap-bin"}) {
    const fs::path target = out / to;
    const CommandResult r = run(std::string(GEOMLOSS_BINARY) + " convert --input '" +
                                (root / "bin").string() + "' --out '" + target.string() + "' --to " + to);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(inspect(target), original) << to;
  }
  EXPECT_TRUE(fs::is_regular_file(out / "colmap-txt" / "points3D.txt"));
  EXPECT_TRUE(fs::is_regular_file(out / "colmap-bin" / "points3D.bin"));
  // A Bundler input converts too; its numbers survive the trip.
  const fs::path bundle = root / "bundler" / "bundle.bundle.out";
  const CommandResult b = run(std::string(GEOMLOSS_BINARY) + " convert --input '" + bundle.string() +
                              "' --out '" + (out / "from-bundler").string() + "' --to colmap-bin");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(inspect(out / "from-bundler"), inspect(bundle));
  const CommandResult bad = run(std::string(GEOMLOSS_BINARY) + " convert --input '" + (root / "bin").string() +
                                "' --out '" + (out / "x").string() + "' --to ply");
  EXPECT_NE(bad.exit_code, 0);
  fs::remove_all(out);
}

TEST(InspectCli, BadInputIsOneErrorLine) {
  const fs::path missing = fs::temp_directory_path() / "geomloss_no_such_model";
  const CommandResult r = run(std::string(GEOMLOSS_BINARY) + " inspect '" + missing.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "geomloss: error: " + missing.string() + ": no such file or folder\n");

  const fs::path garbage = fs::temp_directory_path() / "geomloss_garbage.nvm";
  { std::FILE* f = std::fopen(garbage.c_str(), "w"); std::fputs("NVM_V3\n\nabc\n", f); std::fclose(f); }
  const CommandResult g = run(std::string(GEOMLOSS_BINARY) + " inspect '" + garbage.string() + "'");
  EXPECT_EQ(g.exit_code, 1);
  EXPECT_NE(g.output.find(garbage.string() + ": line 3"), std::string::npos) << g.output;
  EXPECT_EQ(std::count(g.output.begin(), g.output.end(), '\n'), 1) << g.output;
  fs::remove(garbage);
}

}  // namespace
