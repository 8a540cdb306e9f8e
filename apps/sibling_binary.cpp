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

std::filesystem::path step_binary() {
  const std::filesystem::path light = sibling_binary("geomloss");
  return std::filesystem::exists(light) ? light : running_binary();
}

}  // namespace geomloss::apps
