#include "geomloss/sfm/binary_io.h"

#include <algorithm>
#include <iterator>
#include <utility>
#include <vector>

namespace geomloss::sfm {

BinaryReader::BinaryReader(std::istream& in, std::string path)
    : in_(&in), path_(std::move(path)) {
  if (!in) throw FormatError(path_, "cannot read the stream (bad state before reading)");
  const std::istream::pos_type start = in.tellg();
  if (start != std::istream::pos_type(-1)) {
    in.seekg(0, std::ios::end);
    const std::istream::pos_type end = in.tellg();
    in.seekg(start);
    if (end != std::istream::pos_type(-1) && in && end >= start) {
      size_ = static_cast<std::uint64_t>(end - start);
      // Small files get a buffer of their size; 16 bytes at least, so that any field fits.
      capacity_ = static_cast<std::size_t>(
          std::max<std::uint64_t>(16, std::min<std::uint64_t>(size_, kBlockBytes)));
      buffer_ = std::make_unique<unsigned char[]>(capacity_);
      pos_ = end_ = buffer_.get();
      return;
    }
  }
  // A stream without a size (a pipe): everything is read into the buffer now.
  in.clear();
  const std::vector<char> all{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  size_ = buffered_ = all.size();
  capacity_ = std::max<std::size_t>(16, all.size());
  buffer_ = std::make_unique<unsigned char[]>(capacity_);
  std::copy(all.begin(), all.end(), buffer_.get());
  pos_ = buffer_.get();
  end_ = pos_ + all.size();
}

void BinaryReader::refill(std::size_t want) {
  unsigned char* const base = buffer_.get();
  const std::size_t kept = static_cast<std::size_t>(end_ - pos_);
  std::memmove(base, pos_, kept);
  pos_ = base;
  end_ = base + kept;
  while (static_cast<std::size_t>(end_ - pos_) < want && buffered_ < size_) {
    const std::size_t room = capacity_ - static_cast<std::size_t>(end_ - base);
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(room, size_ - buffered_));
    in_->read(reinterpret_cast<char*>(base + (end_ - base)), static_cast<std::streamsize>(n));
    const std::size_t got = static_cast<std::size_t>(in_->gcount());
    if (got == 0) fail(buffered_, "read error (the stream ended before its reported size)");
    end_ += got;
    buffered_ += got;
  }
}

const unsigned char* BinaryReader::take_slow(std::size_t n, const char* what) {
  if (remaining() < n) {
    fail(offset_, std::string("expected ") + what + " (" + std::to_string(n) +
                      " bytes), but the file ends after " + std::to_string(remaining()) +
                      " more bytes (truncated file?)");
  }
  refill(n);
  const unsigned char* p = pos_;
  pos_ += n;
  offset_ += n;
  return p;
}

void BinaryReader::fail_not_finite(std::uint64_t at, const char* what, double v) const {
  fail(at, std::string("expected ") + what + " to be a finite number, got " +
               (std::isnan(v) ? "NaN" : "an infinity"));
}

std::string BinaryReader::read_c_string(const char* what) {
  const std::uint64_t at = offset_;
  std::string s;
  for (;;) {
    const std::size_t avail = static_cast<std::size_t>(end_ - pos_);
    const void* nul = std::memchr(pos_, '\0', avail);
    if (nul != nullptr) {
      const std::size_t len = static_cast<std::size_t>(static_cast<const unsigned char*>(nul) - pos_);
      s.append(reinterpret_cast<const char*>(pos_), len);
      pos_ += len + 1;
      offset_ += len + 1;
      return s;
    }
    s.append(reinterpret_cast<const char*>(pos_), avail);
    pos_ += avail;
    offset_ += avail;
    if (remaining() == 0) {
      fail(at, std::string("expected ") + what + " terminated by '\\0', but the file ends first");
    }
    refill(1);
  }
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
