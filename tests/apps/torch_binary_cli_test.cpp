// geomloss and geomloss-torch (apps/torch_commands.h): geomloss never loads LibTorch, lists the
// torch commands, and hands their command lines to geomloss-torch with the same arguments,
// output and exit code. What the dynamic loader loads is read from its own trace (LD_DEBUG).
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geomloss/testing/command.h"

namespace {

namespace fs = std::filesystem;
using geomloss::testing::run_command;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kGeomloss = GEOMLOSS_BINARY;
const std::string kTorchBinary = (fs::path(GEOMLOSS_BINARY).parent_path() / "geomloss-torch").string();

// The command's output with the loader's list of the libraries it opened.
std::string with_loaded_libraries(const std::string& command) {
  return run_command("LD_DEBUG=libs " + command).output;
}

TEST(TorchBinary, GeomlossLoadsNoLibTorch) {
  for (const std::string args : {"--help", "inspect --help", "synth --help", "localize --help"}) {
    const std::string trace = with_loaded_libraries(kGeomloss + " " + args);
    EXPECT_THAT(trace, HasSubstr("libstdc++")) << "no loader trace for '" << args << "'";
    EXPECT_THAT(trace, Not(HasSubstr("libtorch"))) << "geomloss " << args << " loaded LibTorch";
  }
}

TEST(TorchBinary, LoaderTraceSeesLibTorchInGeomlossTorch) {
  // The control: the same trace does show LibTorch where it is loaded.
  EXPECT_THAT(with_loaded_libraries(kTorchBinary + " --help"), HasSubstr("libtorch"));
}

TEST(TorchBinary, HelpListsTheTorchCommands) {
  const auto r = run_command(kGeomloss + " --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"train", "eval", "demo", "sweep-beta", "inspect", "localize"}) {
    EXPECT_THAT(r.output, HasSubstr(std::string("\n  ") + name)) << r.output;
  }
}

TEST(TorchBinary, TorchCommandsAreGeomlossTorchsOwn) {
  for (const char* command : {"train --help", "eval --help", "demo --help", "sweep-beta --help"}) {
    const auto handed = run_command(kGeomloss + " " + command);
    const auto direct = run_command(kTorchBinary + " " + command);
    EXPECT_EQ(handed.exit_code, 0) << command;
    // The same text, but for the usage line, which names the binary the user ran (argv[0] is
    // passed on).
    std::string expected = direct.output;
    const std::string torch_usage = "Usage: " + kTorchBinary + " ";
    ASSERT_NE(expected.find(torch_usage), std::string::npos) << direct.output;
    expected.replace(expected.find(torch_usage), torch_usage.size(), "Usage: " + kGeomloss + " ");
    EXPECT_EQ(handed.output, expected) << command;
    EXPECT_THAT(handed.output, HasSubstr("--out")) << command;
  }
  // Errors and exit codes come back unchanged.
  const auto handed = run_command(kGeomloss + " train --data /nonexistent/dataset --out /nonexistent/run");
  const auto direct = run_command(kTorchBinary + " train --data /nonexistent/dataset --out /nonexistent/run");
  EXPECT_NE(handed.exit_code, 0);
  EXPECT_EQ(handed.exit_code, direct.exit_code);
  EXPECT_THAT(handed.output, HasSubstr("/nonexistent/dataset"));
}

TEST(TorchBinary, MissingGeomlossTorchIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / ("geomloss_torch_binary_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(kGeomloss, dir / "geomloss", fs::copy_options::overwrite_existing);
  const auto r = run_command((dir / "geomloss").string() + " train --help");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr((dir / "geomloss-torch").string()));
  EXPECT_THAT(r.output, HasSubstr("does not exist"));
  // The other commands do not need it.
  EXPECT_EQ(run_command((dir / "geomloss").string() + " inspect --help").exit_code, 0);
  fs::remove_all(dir);
}

}  // namespace
