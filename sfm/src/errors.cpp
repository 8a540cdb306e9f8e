#include "geomloss/sfm/errors.h"

#include <utility>

namespace geomloss::sfm {
namespace {

std::string compose(const std::string& path, FormatError::Where where, std::uint64_t position,
                    const std::string& what) {
  std::string out = path.empty() ? std::string("<unnamed>") : path;
  switch (where) {
    case FormatError::Where::kFile:
      break;
    case FormatError::Where::kLine:
      out += ": line " + std::to_string(position);
      break;
    case FormatError::Where::kByteOffset:
      out += ": byte offset " + std::to_string(position);
      break;
  }
  return out + ": " + what;
}

}  // namespace

FormatError::FormatError(std::string path, const std::string& what)
    : FormatError(std::move(path), Where::kFile, 0, what) {}

FormatError::FormatError(std::string path, Where where, std::uint64_t position,
                         const std::string& what)
    : std::runtime_error(compose(path, where, position, what)),
      path_(std::move(path)),
      where_(where),
      position_(position),
      detail_(what) {}

}  // namespace geomloss::sfm
