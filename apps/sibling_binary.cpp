#include "sibling_binary.h"

#include <stdexcept>
#include <system_error>

namespace geomloss::apps {

std::filesystem::path running_binary() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the geomloss binary itself (/proc/self/exe: " + ec.message() + ")");
  return p;
}

std::filesystem::path sibling_binary(const std::string& name) { return running_binary().parent_path() / name; }

}  // namespace geomloss::apps
