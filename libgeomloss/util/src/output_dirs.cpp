#include "geomloss/util/output_dirs.h"

#include <stdexcept>
#include <system_error>

namespace geomloss::util {

void prepare_output_dir(const std::filesystem::path& dir, const std::vector<std::string>& results,
                        const std::string& holds, bool overwrite) {
  std::error_code ec;
  for (const std::string& entry : results) {
    const std::filesystem::path p = dir / entry;
    if (!std::filesystem::exists(p, ec)) continue;
    if (!overwrite) {
      throw std::runtime_error(dir.string() + " already holds " + holds + " (" + p.string() +
                               "): choose another --out, or pass --overwrite to replace it");
    }
    std::filesystem::remove_all(p, ec);
    if (ec) throw std::runtime_error("--overwrite: cannot remove " + p.string() + ": " + ec.message());
  }
}

}  // namespace geomloss::util
