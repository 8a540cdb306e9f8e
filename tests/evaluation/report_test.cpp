// The report index (report.h): index.md's links and images, index.html self-contained (every
// image a data URI whose bytes are the PNG's, checked against the `base64` tool), and opened
// by headless Chromium (Debian's chromium package) without console messages.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <regex>

#include "geomloss/testing/evaluations.h"
#include "geomloss/evaluation/report.h"
#include "geomloss/evaluation/tables.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::read_file_bytes;
using testing::TempDir;

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// Runs a shell command (paths in tests are plain), stdout captured.
CommandResult run(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string chromium_binary() {
  if (const char* env = std::getenv("GEOMLOSS_CHROMIUM"); env != nullptr && *env != '\0') return env;
  for (const char* name : {"chromium", "chromium-browser"}) {
    const CommandResult r = run(std::string("command -v ") + name + " 2>/dev/null");
    if (r.exit_code == 0 && !r.out.empty()) return r.out.substr(0, r.out.find('\n'));
  }
  return {};
}

struct PageLoad {
  std::string dom;
  std::vector<std::string> console;  // Chromium's CONSOLE log lines
};

// Opens `page` in headless Chromium with a fresh profile; the DOM after loading and the
// console messages it logged to stderr.
PageLoad open_in_chromium(const std::string& chromium, const fs::path& page, const fs::path& tmp) {
  const fs::path err = tmp / "chromium.err";
  const std::string command =
      "timeout 120 '" + chromium + "' --headless --disable-gpu --no-sandbox --no-first-run "
      "--enable-logging=stderr --v=0 --user-data-dir='" + (tmp / "profile").string() +
      "' --dump-dom 'file://" + fs::absolute(page).string() + "' 2>'" + err.string() + "'";
  const CommandResult r = run(command);
  EXPECT_EQ(r.exit_code, 0) << command << "\n" << read_file_bytes(err);
  PageLoad load{r.out, {}};
  std::istringstream lines(read_file_bytes(err));
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find(":CONSOLE") != std::string::npos) load.console.push_back(line);
  }
  return load;
}

class ReportTest : public ::testing::Test {
 protected:
  ReportTest() : tmp_("report") {
    Report report;
    report.title = "Fixture <report>";
    report.sources = {"evals/a", "evals/b"};
    Table t;
    t.title = "A table";
    t.header = {plain_cell("name"), plain_cell("value")};
    t.rows = {{plain_cell("x & y"), plain_cell("1.50")},
              {plain_cell("z"), TableCell{"does not converge", "does not converge", {"does not converge"}, 1}}};
    t.notes = {"a note"};
    report.tables.push_back({t, "table_a"});
    PlotOptions small;
    small.width = 320;
    small.height = 240;
    report.figures.push_back({"Position errors", plot_error_cdf({{"a", {1, 2, 3}}}, "m", "cdf",
                                                                dir() / "plots" / "cdf", small)});
    report.figures.push_back({"Rotation errors", plot_error_cdf({{"b", {4, 5}}}, "deg", "cdf",
                                                                dir() / "plots" / "rot", small)});
    report.messages = {"map skipped: no dataset_dir"};
    write_report_index(report, dir());
  }
  fs::path dir() const { return tmp_.path() / "out"; }
  TempDir tmp_;
};

TEST_F(ReportTest, MarkdownIndexLinksTablesAndShowsPlots) {
  const std::string md = read_file_bytes(dir() / "index.md");
  EXPECT_EQ(md.rfind("# Fixture <report>\n", 0), 0u) << md;
  EXPECT_NE(md.find("- `evals/a`\n"), std::string::npos);
  EXPECT_NE(md.find("| x & y | 1.50 |\n"), std::string::npos);
  EXPECT_NE(md.find("Files: [Markdown](table_a.md), [LaTeX](table_a.tex), [CSV](table_a.csv)"),
            std::string::npos);
  EXPECT_NE(md.find("![Position errors](plots/cdf.png)"), std::string::npos);
  EXPECT_NE(md.find("[SVG](plots/rot.svg), [gnuplot script](plots/rot.gp)"), std::string::npos);
  EXPECT_NE(md.find("- map skipped: no dataset_dir\n"), std::string::npos);
}

TEST_F(ReportTest, HtmlIsSelfContained) {
  const std::string html = read_file_bytes(dir() / "index.html");
  EXPECT_NE(html.find("<title>Fixture &lt;report&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<td>x &amp; y</td>"), std::string::npos);
  // Every src is a data URI, and each decodes to its PNG's bytes (checked with the base64
  // tool of coreutils as an independent encoder).
  const std::regex src("src=\"([^\"]*)\"");
  std::vector<std::string> sources;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it) {
    sources.push_back((*it)[1]);
  }
  ASSERT_EQ(sources.size(), 2u);
  const std::string prefix = "data:image/png;base64,";
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(sources[i].rfind(prefix, 0), 0u);
    const fs::path png = dir() / "plots" / (i == 0 ? "cdf.png" : "rot.png");
    const CommandResult b64 = run("base64 -w0 '" + png.string() + "'");
    ASSERT_EQ(b64.exit_code, 0);
    EXPECT_EQ(sources[i].substr(prefix.size()), b64.out);
  }
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);  // nothing to fetch
}

TEST(evaluation_report, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST_F(ReportTest, HtmlOpensInHeadlessChromiumWithoutConsoleErrors) {
  const std::string chromium = chromium_binary();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (Debian package `chromium`, which "
                    "scripts/install-deps.sh installs; or set GEOMLOSS_CHROMIUM): HTML check skipped";
  }
  // The check can fail: a page that logs to the console is caught.
  const fs::path bad = tmp_.path() / "bad.html";
  std::ofstream(bad) << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>b</title></head>"
                        "<body><script>console.error('boom')</script></body></html>";
  EXPECT_FALSE(open_in_chromium(chromium, bad, tmp_.path()).console.empty());

  const PageLoad page = open_in_chromium(chromium, dir() / "index.html", tmp_.path());
  EXPECT_TRUE(page.console.empty()) << page.console.front();
  // Chromium parsed what we wrote: the table, the note and both images are in its DOM.
  EXPECT_NE(page.dom.find("<caption>A table</caption>"), std::string::npos) << page.dom.substr(0, 500);
  EXPECT_NE(page.dom.find("<td>does not converge</td>"), std::string::npos);
  EXPECT_NE(page.dom.find("<figcaption>Rotation errors</figcaption>"), std::string::npos);
  std::size_t images = 0;
  for (std::size_t at = page.dom.find("<img"); at != std::string::npos; at = page.dom.find("<img", at + 1)) ++images;
  EXPECT_EQ(images, 2u);
}

}  // namespace
}  // namespace geomloss::evaluation
