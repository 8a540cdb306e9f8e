// The commands of docs/reproducing.md and README.md run as written: every fenced block's command
// lines, on miniature format-faithful copies of Cambridge Landmarks, 7-Scenes and Dubrovnik 6K
// (geomloss/testing/miniatures.h), with only the overrides docs/reproducing.md lists ("How these commands
// are tested"): small budgets, the CPU, random weights, small images.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/testing/command.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/miniatures.h"

#ifndef GEOMLOSS_BINARY
#error "GEOMLOSS_BINARY must name the geomloss executable"
#endif
#ifndef GEOMLOSS_SOURCE_DIR
#error "GEOMLOSS_SOURCE_DIR must name the source tree"
#endif

namespace {

namespace fs = std::filesystem;
using geomloss::testing::TempDir;

struct DocCommand {
  std::string file;
  int line = 0;
  std::string text;
};

// The command lines of the fenced blocks of a Markdown file: blank and comment lines skipped, a
// trailing " # comment" dropped, lines ending in '\' joined with the next.
std::vector<DocCommand> fenced_commands(const fs::path& markdown) {
  std::ifstream in(markdown);
  std::vector<DocCommand> out;
  bool fenced = false;
  std::string line, pending;
  int number = 0, start = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("```", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    if (!fenced) continue;
    const std::size_t first = line.find_first_not_of(" \t");
    if (pending.empty() && (first == std::string::npos || line[first] == '#')) continue;
    if (pending.empty()) start = number;
    // A comment after the command: '#' after a blank, outside quotes.
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"' || line[i] == '\'') quoted = !quoted;
      if (!quoted && line[i] == '#' && i > 0 && (line[i - 1] == ' ' || line[i - 1] == '\t')) {
        line.erase(i);
        break;
      }
    }
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (!line.empty() && line.back() == '\\') {
      pending += line.substr(0, line.size() - 1) + " ";
      continue;
    }
    out.push_back({markdown.filename().string(), start, pending + line});
    pending.clear();
  }
  return out;
}

// The overrides docs/reproducing.md lists, and nothing else.
std::string with_overrides(std::string c) {
  c = std::regex_replace(c, std::regex("--iterations [0-9]+"), "--iterations 2");
  c = std::regex_replace(c, std::regex("--device cuda"), "--device cpu");
  c = std::regex_replace(c, std::regex("--weights DEFAULT"), "--weights none");
  if (c.rfind("geomloss train ", 0) == 0 || c.rfind("geomloss sweep-beta ", 0) == 0) {
    c += " --batch 2 --resize 64 --crop 64 --workers 1";
  }
  return c;
}

TEST(DocsCommands, EveryFencedCommandRunsOnTheMiniatureDatasets) {
  const fs::path source = GEOMLOSS_SOURCE_DIR;
  std::vector<DocCommand> commands;
  for (const char* doc : {"docs/reproducing.md", "README.md"}) {
    const auto found = fenced_commands(source / doc);
    std::cout << doc << ": " << found.size() << " commands\n";
    commands.insert(commands.end(), found.begin(), found.end());
  }
  ASSERT_GE(commands.size(), 19u);  // as docs/reproducing.md holds today

  TempDir tmp("docs_commands");
  const fs::path work = tmp.path() / "work";
  const geomloss::testing::SfmMiniature m = geomloss::testing::render_sfm_miniature(tmp.path() / "render");
  geomloss::testing::write_cambridge(m, work / "KingsCollege");
  geomloss::testing::write_dubrovnik(m, work / "Dubrovnik6K", work / "Dubrovnik6K-photos");
  geomloss::testing::write_seven_scenes(work / "chess");
  fs::create_directory_symlink(source / "scripts", work / "scripts");
  const std::string path = fs::path(GEOMLOSS_BINARY).parent_path().string();

  for (const DocCommand& c : commands) {
    const std::string command = with_overrides(c.text);
    // Every line is something a user types; none is left out unrun.
    ASSERT_TRUE(command.rfind("geomloss ", 0) == 0 || command.rfind("for ", 0) == 0 ||
                command.rfind("/usr/bin/python3 ", 0) == 0)
        << c.file << " line " << c.line << ": " << c.text;
    geomloss::testing::write_file(tmp.path() / "command.sh", "set -euo pipefail\n" + command + "\n");
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = geomloss::testing::run_command("cd '" + work.string() + "' && PATH='" + path + "':\"$PATH\" bash '" +
                                                  (tmp.path() / "command.sh").string() + "'");
    std::cout << "$ " << command << "  ("
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s)\n";
    ASSERT_EQ(r.exit_code, 0) << c.file << " line " << c.line << ": " << command << "\n" << r.output;
  }

  // What the commands were for.
  EXPECT_TRUE(fs::exists(work / "data" / "chess" / "metadata.json"));
  const auto keys = nlohmann::json::parse(geomloss::testing::read_file_bytes(work / "evals" / "dubrovnik-baseline" / "summary.json"));
  EXPECT_EQ(keys["settings"]["map"], "keys");
  EXPECT_EQ(keys["accuracy_threshold"]["position_m"], 10.0);
  const auto kings = nlohmann::json::parse(geomloss::testing::read_file_bytes(work / "evals" / "kings-geom" / "summary.json"));
  EXPECT_EQ(kings["scene"], "King's College");
  const auto geom = nlohmann::json::parse(geomloss::testing::read_file_bytes(work / "runs" / "kings-geom" / "settings.json"));
  EXPECT_EQ(geom["backbone"], "googlenet");  // the fine-tune kept the init run's network
  EXPECT_NE(geomloss::testing::read_file_bytes(work / "report" / "datasets.md").find("Cambridge Landmarks | 6 | 8380"),
            std::string::npos);
  EXPECT_NE(geomloss::testing::read_file_bytes(work / "report" / "loss_functions_king-s-college.md")
                .find("accuracy (< 2 m, 5°)"),
            std::string::npos);
  EXPECT_NE(geomloss::testing::read_file_bytes(work / "report-dubrovnik" / "mean_median_dubrovnik-6k.md")
                .find("| P2F (paper) | 18.30 | 9.30 | -- | -- |"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(work / "sweep" / "beta_sweep.png"));
}

}  // namespace
