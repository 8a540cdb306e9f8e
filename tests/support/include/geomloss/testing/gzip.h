// gzip-compressing bytes in tests (key files as Bundler and Dubrovnik 6K ship them: NAME.key.gz).
#pragma once

#include <zlib.h>

#include <stdexcept>
#include <string>

namespace geomloss::testing {

// `bytes` as one gzip member (zlib's deflate at `level`).
inline std::string gzip_bytes(const std::string& bytes, int level = Z_DEFAULT_COMPRESSION) {
  z_stream z{};
  // 16 + MAX_WBITS: a gzip header and trailer.
  if (deflateInit2(&z, level, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("gzip_bytes: deflateInit2 failed");
  }
  std::string out(deflateBound(&z, static_cast<uLong>(bytes.size())) + 64, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  const std::size_t written = out.size() - z.avail_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("gzip_bytes: deflate did not finish");
  out.resize(written);
  return out;
}

}  // namespace geomloss::testing
