// Running gnuplot as a child process (gnuplot.h).
#include "gnuplot.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "geomloss/util/subprocess.h"
#include "geomloss/util/text_files.h"

namespace geomloss::evaluation::detail {

namespace fs = std::filesystem;

namespace {

std::string gnuplot_binary(const PlotOptions& options) {
  if (!options.gnuplot.empty()) return options.gnuplot;
  if (const char* env = std::getenv("GEOMLOSS_GNUPLOT"); env != nullptr && *env != '\0') return env;
  return "gnuplot";
}

// Runs `binary script` with stdout and stderr into `log`.
util::ProcessResult run_gnuplot(const std::string& binary, const fs::path& script, const fs::path& log) {
  util::ProcessOptions options;
  options.output = log;
  options.null_stdin = true;
  options.search_path = true;
  try {
    return util::run_process({binary, script.string()}, options);
  } catch (const std::system_error& e) {
    throw std::runtime_error(fmt::format(
        "cannot start '{}' for {}: {} (install Debian's gnuplot-nox, or set GEOMLOSS_GNUPLOT)",
        binary, script.string(), std::strerror(e.code().value())));
  }
}

}  // namespace

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    if (c == '\n' || c == '\r') c = ' ';  // a line break would end the command
    out += c;
  }
  return out + "'";
}

std::string gnuplot_preamble() { return "set encoding utf8\n"; }

std::string data_block(const std::string& name, const std::vector<std::vector<double>>& rows) {
  std::string out = "$" + name + " << EOD\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i > 0) out += ' ';
      out += fmt::format("{:.9g}", row[i]);
    }
    out += '\n';
  }
  return out + "EOD\n";
}

PlotFiles render_with_gnuplot(const std::string& body, const fs::path& stem,
                              const PlotOptions& options) {
  if (options.width < 16 || options.height < 16 || options.width > 10000 ||
      options.height > 10000) {
    throw std::invalid_argument(fmt::format("plot size {}x{}: expected 16..10000 pixels each way",
                                            options.width, options.height));
  }
  PlotFiles files;
  files.png = fs::path(stem.string() + ".png");
  files.svg = fs::path(stem.string() + ".svg");
  files.script = fs::path(stem.string() + ".gp");
  if (stem.has_parent_path()) fs::create_directories(stem.parent_path());
  for (const fs::path& p : {files.png, files.svg}) fs::remove(p);

  // Both terminals are noenhanced: user text (labels such as "loss_x") is printed as given.
  std::string script = "# Written by geomloss; run `gnuplot " + files.script.filename().string() +
                       "` to redraw.\n" + gnuplot_preamble();
  script += fmt::format("set terminal pngcairo noenhanced size {},{} font 'sans,10'\n",
                        options.width, options.height);
  script += "set output " + gnuplot_quote(files.png.string()) + "\n" + body;
  script += "unset multiplot\nset output\n";
  script += fmt::format("reset\nset terminal svg noenhanced size {},{} font 'sans,10'\n",
                        options.width, options.height);
  script += "set output " + gnuplot_quote(files.svg.string()) + "\n" + body;
  script += "unset multiplot\nset output\n";
  util::write_text(files.script, script);
  const fs::path log = fs::path(stem.string() + ".gnuplot.log");
  const util::ProcessResult run = run_gnuplot(gnuplot_binary(options), files.script, log);
  const std::string messages = fs::is_regular_file(log) ? util::read_text(log) : std::string();
  std::string problem;
  if (!run.exited() || run.exit_code != 0) {
    problem = run.exited() ? fmt::format("exited with status {}", run.exit_code)
                           : std::string("was killed by a signal");
  } else {
    for (const fs::path& p : {files.png, files.svg}) {
      std::error_code ec;
      if (!fs::exists(p) || fs::file_size(p, ec) == 0) problem = "did not write " + p.string();
    }
  }
  if (!problem.empty()) {
    throw std::runtime_error("gnuplot " + problem + " on " + files.script.string() +
                             (messages.empty() ? std::string() : ":\n" + messages));
  }
  fs::remove(log);
  return files;
}

}  // namespace geomloss::evaluation::detail
