// The one overwrite rule of every command that writes a directory of results (import, synth,
// train, eval, localize): a folder that already holds that command's results is refused, naming
// the file found and --overwrite; with --overwrite those results (and only those: never the rest
// of the folder) are removed first. An empty or new folder, or one holding other files (an
// experiment step's stamp), is used as it is.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace geomloss::util {

// `results`: the entries (files or folders, relative to `dir`) the command writes; `holds`: what
// they are, for the message ("an evaluation"). std::runtime_error without `overwrite`: "DIR
// already holds an evaluation (DIR/summary.json): choose another --out, or pass --overwrite to
// replace it".
void prepare_output_dir(const std::filesystem::path& dir, const std::vector<std::string>& results,
                        const std::string& holds, bool overwrite);

}  // namespace geomloss::util
