// Files the programs read at run time (the paper's published numbers, ...). They are installed
// in PREFIX/share/geomloss/ and copied to BUILD/share/geomloss/ by the build, and found from the
// file that holds the running code (a program in PREFIX/bin, the Python module in
// PREFIX/lib/python3/dist-packages/geomloss, a test in BUILD/tests/...), never through a path
// compiled in: an installed program works wherever its prefix is moved and whether or not the
// source tree still exists.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace geomloss::util {

// The folders searched for NAME, in order: $GEOMLOSS_DATA_DIR when set (alone: a user who sets
// it means it), else share/geomloss under the folder of the file holding this code and under
// each of its first kDataSearchDepth parents.
inline constexpr int kDataSearchDepth = 4;
std::vector<std::filesystem::path> data_search_path();

// The first data_search_path() folder holding NAME, joined with NAME; when none holds it, the
// place NAME has beside a program in PREFIX/bin (PREFIX/share/geomloss/NAME), so the caller's
// "cannot open" names where the file belongs.
std::filesystem::path data_file(const std::string& name);

}  // namespace geomloss::util
