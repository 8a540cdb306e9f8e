#include "geomloss/datasets/image_header.h"

#include <algorithm>
#include <fstream>
#include <string>

namespace geomloss::datasets {
namespace {

std::uint32_t big_endian_u32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

}  // namespace

std::optional<std::pair<std::uint64_t, std::uint64_t>> read_image_size(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char*>(head), 2);
  if (in.gcount() != 2) return std::nullopt;
  if (head[0] == 0x89 && head[1] == 'P') {
    in.read(reinterpret_cast<char*>(head + 2), 22);
    if (in.gcount() != 22) return std::nullopt;
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (!std::equal(sig, sig + 8, head) || std::string(reinterpret_cast<char*>(head + 12), 4) != "IHDR") {
      return std::nullopt;
    }
    const std::uint32_t w = big_endian_u32(head + 16), h = big_endian_u32(head + 20);
    if (w == 0 || h == 0) return std::nullopt;
    return std::make_pair(std::uint64_t(w), std::uint64_t(h));
  }
  if (head[0] != 0xFF || head[1] != 0xD8) return std::nullopt;
  // JPEG: walk the marker segments to the first start-of-frame (SOF0..SOF15 but DHT C4,
  // JPG C8, DAC CC), whose payload is precision (1), height (2), width (2).
  for (;;) {
    int c = in.get();
    if (c != 0xFF) return std::nullopt;
    while (c == 0xFF) c = in.get();
    if (c == EOF) return std::nullopt;
    const int marker = c;
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // end / scan before a frame
    unsigned char len_bytes[2];
    in.read(reinterpret_cast<char*>(len_bytes), 2);
    if (in.gcount() != 2) return std::nullopt;
    const int len = (len_bytes[0] << 8) | len_bytes[1];
    if (len < 2) return std::nullopt;
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      unsigned char p[5];
      in.read(reinterpret_cast<char*>(p), 5);
      if (in.gcount() != 5) return std::nullopt;
      const std::uint64_t h = (std::uint64_t(p[1]) << 8) | p[2];
      const std::uint64_t w = (std::uint64_t(p[3]) << 8) | p[4];
      if (w == 0 || h == 0) return std::nullopt;
      return std::make_pair(w, h);
    }
    in.seekg(len - 2, std::ios::cur);
    if (!in) return std::nullopt;
  }
}

}  // namespace geomloss::datasets
