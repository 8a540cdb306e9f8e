#include "geomloss/util/data_files.h"

#include <dlfcn.h>

#include <cstdlib>
#include <system_error>

namespace geomloss::util {

namespace fs = std::filesystem;

namespace {

// The executable or shared object this function was loaded from. dladdr names a shared object
// by the path it was opened with, and the main program by argv[0] (possibly relative, or not a
// path at all), so the program itself is taken from /proc/self/exe.
fs::path code_file() {
  Dl_info info{};
  std::error_code ec;
  if (dladdr(reinterpret_cast<void*>(&code_file), &info) != 0 && info.dli_fname != nullptr) {
    const fs::path named = info.dli_fname;
    if (named.is_absolute() && fs::exists(named, ec)) {
      const fs::path resolved = fs::canonical(named, ec);
      if (!ec) {
        const fs::path exe = fs::canonical("/proc/self/exe", ec);
        if (ec || resolved != exe) return resolved;  // a shared object (the Python module)
      }
    }
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  return ec ? fs::current_path() / "unknown" : exe;
}

}  // namespace

std::vector<fs::path> data_search_path() {
  if (const char* dir = std::getenv("GEOMLOSS_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return {fs::path(dir)};
  }
  std::vector<fs::path> out;
  fs::path dir = code_file().parent_path();
  for (int level = 0; level <= kDataSearchDepth; ++level) {
    out.push_back(dir / "share" / "geomloss");
    if (!dir.has_parent_path() || dir.parent_path() == dir) break;
    dir = dir.parent_path();
  }
  return out;
}

fs::path data_file(const std::string& name) {
  const std::vector<fs::path> folders = data_search_path();
  std::error_code ec;
  for (const fs::path& folder : folders) {
    if (fs::is_regular_file(folder / name, ec)) return folder / name;
  }
  return (folders.size() > 1 ? folders[1] : folders[0]) / name;
}

}  // namespace geomloss::util
