// The one exception every reader (sfm/, datasets/) throws on bad input. Its message names the file,
// the place (a 1-based line for text, a 0-based byte offset for binary) and what was
// expected there, e.g.
//   "model/images.txt: line 7: field 3 'abc': expected a finite number"
//   "model/points3D.bin: byte offset 1234: track length 1152921504606846976 needs ..."
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace geomloss::sfm {

class FormatError : public std::runtime_error {
 public:
  enum class Where { kFile, kLine, kByteOffset };

  // A problem with the file as a whole (missing file, cross-file inconsistency without a
  // known place).
  FormatError(std::string path, const std::string& what);
  // Where::kLine: `position` is a 1-based line; Where::kByteOffset: a 0-based byte offset.
  FormatError(std::string path, Where where, std::uint64_t position, const std::string& what);

  const std::string& path() const { return path_; }
  Where where() const { return where_; }
  // The line (kLine) or byte offset (kByteOffset); 0 for kFile.
  std::uint64_t position() const { return position_; }
  // The message without the "path: line N: " prefix.
  const std::string& detail() const { return detail_; }

 private:
  std::string path_;
  Where where_;
  std::uint64_t position_;
  std::string detail_;
};

}  // namespace geomloss::sfm
