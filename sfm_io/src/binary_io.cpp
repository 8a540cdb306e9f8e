#include "geomloss/sfm/binary_io.h"

#include <cmath>
#include <iterator>
#include <utility>

namespace geomloss::sfm {

BinaryReader::BinaryReader(std::istream& in, std::string path)
    : in_(&in), path_(std::move(path)) {
  if (!in) throw FormatError(path_, "cannot read the stream (bad state before reading)");
  const std::istream::pos_type start = in.tellg();
  bool sized = false;
  if (start != std::istream::pos_type(-1)) {
    in.seekg(0, std::ios::end);
    const std::istream::pos_type end = in.tellg();
    in.seekg(start);
    if (end != std::istream::pos_type(-1) && in && end >= start) {
      size_ = static_cast<std::uint64_t>(end - start);
      sized = true;
    }
  }
  if (!sized) {
    in.clear();
    std::string all{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    size_ = all.size();
    owned_ = std::make_unique<std::istringstream>(std::move(all));
    in_ = owned_.get();
  }
}

void BinaryReader::read_bytes(unsigned char* out, std::size_t n, const char* what) {
  if (remaining() < n) {
    fail(offset_, std::string("expected ") + what + " (" + std::to_string(n) +
                      " bytes), but the file ends after " + std::to_string(remaining()) +
                      " more bytes (truncated file?)");
  }
  in_->read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
  if (static_cast<std::size_t>(in_->gcount()) != n) {
    fail(offset_, std::string("read error while reading ") + what);
  }
  offset_ += n;
}

double BinaryReader::read_finite_double(const char* what) {
  const std::uint64_t at = offset_;
  const double v = read<double>(what);
  if (!std::isfinite(v)) {
    fail(at, std::string("expected ") + what + " to be a finite number, got " +
                 (std::isnan(v) ? "NaN" : "an infinity"));
  }
  return v;
}

std::string BinaryReader::read_c_string(const char* what) {
  const std::uint64_t at = offset_;
  std::string s;
  std::getline(*in_, s, '\0');
  if (in_->eof() || in_->fail()) {
    fail(at, std::string("expected ") + what + " terminated by '\\0', but the file ends first");
  }
  offset_ += s.size() + 1;
  return s;
}

void BinaryReader::check_count(std::uint64_t count, std::uint64_t min_item_bytes,
                               const char* what, std::uint64_t count_offset) const {
  if (min_item_bytes > 0 && count > remaining() / min_item_bytes) {
    fail(count_offset, std::string("count of ") + what + " is " + std::to_string(count) +
                           ", but the " + std::to_string(remaining()) +
                           " bytes left hold at most " +
                           std::to_string(remaining() / min_item_bytes) + " (" +
                           std::to_string(min_item_bytes) + " bytes each)");
  }
}

void BinaryReader::expect_end() const {
  if (remaining() != 0) {
    fail(offset_, "expected the end of the file after the last record, but " +
                      std::to_string(remaining()) + " bytes are left (wrong count?)");
  }
}

void BinaryReader::fail(std::uint64_t offset, const std::string& what) const {
  throw FormatError(path_, FormatError::Where::kByteOffset, offset, what);
}

}  // namespace geomloss::sfm
