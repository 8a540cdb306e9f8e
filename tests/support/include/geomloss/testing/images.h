// Image files with the defects real datasets have: an EXIF orientation tag (phone photos), a
// file cut short (an interrupted copy).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace geomloss::testing {

// The JPEG `jpeg` with an EXIF APP1 segment holding only an Orientation tag (1-8; 6 means
// "rotate 90 degrees clockwise to display") inserted after its start-of-image marker.
inline std::string with_exif_orientation(const std::string& jpeg, int orientation) {
  if (jpeg.size() < 4 || static_cast<unsigned char>(jpeg[0]) != 0xFF || static_cast<unsigned char>(jpeg[1]) != 0xD8) {
    throw std::invalid_argument("with_exif_orientation: not a JPEG");
  }
  // "Exif\0\0", a big-endian TIFF header, IFD0 with one entry (0x0112 SHORT 1 = orientation),
  // no next IFD.
  const unsigned char body[] = {'E', 'x', 'i', 'f', 0, 0, 'M', 'M', 0, 0x2A, 0, 0, 0, 8, 0, 1, 0x01, 0x12, 0, 3, 0, 0,
                                0, 1, 0, static_cast<unsigned char>(orientation), 0, 0, 0, 0, 0, 0};
  const std::size_t length = sizeof(body) + 2;
  std::string app1 = {'\xFF', '\xE1', static_cast<char>(length >> 8), static_cast<char>(length & 0xFF)};
  app1.append(reinterpret_cast<const char*>(body), sizeof(body));
  return jpeg.substr(0, 2) + app1 + jpeg.substr(2);
}

}  // namespace geomloss::testing
