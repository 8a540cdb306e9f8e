// SIFT key files in David Lowe's format (`NAME.key`), plain or gzip-compressed (`NAME.key.gz`,
// as Bundler and the Dubrovnik 6K / Rome 16K distributions ship them; docs/formats.md):
//
//   N L                      the number of keys and the descriptor length (128 for SIFT)
//   row col scale orientation        one line per key: pixel position (row first), scale,
//   d1 d2 ... dL                     orientation in radians; then L integers 0..255, which
//                                    Lowe's program writes 20 per line
//
// Fields are separated by any run of spaces, TABs and line breaks (CRLF allowed), so the
// descriptor may be laid out over any number of lines. gzip is recognised by its magic bytes
// (1F 8B), not by the file name; concatenated gzip members are read as one file.
//
// Pixels: Lowe's row and column put the centre of the top-left pixel at (0, 0), as OpenCV and
// VLFeat do; the scene model puts it at (0.5, 0.5) (docs/formats.md), so key k is at the
// scene-model pixel (col + 0.5, row + 0.5) (`LoweKey::pixel`).
//
// Bad input throws FormatError naming the file and what was expected: for the text, the
// 1-based line (of the decompressed text) of a field that does not parse, a count that the
// bytes left cannot hold (checked before anything is allocated), a descriptor value above
// 255, a non-positive scale, a missing key (truncated file) or data after the last key; for
// the gzip layer, the byte offset of corrupt or truncated compressed data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geomloss/sfm/errors.h"

namespace geomloss::sfm {

struct LoweKey {
  double row = 0, col = 0;  // Lowe's pixel position (top-left pixel centre at (0, 0))
  double scale = 0;         // > 0
  double orientation = 0;   // radians
  // The scene model's pixel of the key: (col + 0.5, row + 0.5).
  Eigen::Vector2d pixel() const { return {col + 0.5, row + 0.5}; }
};

struct LoweKeyFile {
  std::vector<LoweKey> keys;
  std::size_t descriptor_length = 128;
  // keys.size() x descriptor_length values, key after key; empty when read without them.
  std::vector<std::uint8_t> descriptors;
};

struct LoweReadOptions {
  bool descriptors = true;  // false: the values are checked but not kept (positions only)
  // The largest decompressed size accepted (a gzip file expands about 3x; a bomb far more).
  std::uint64_t max_text_bytes = std::uint64_t{4} << 30;
};

// The text of a key file (already decompressed). `path` names it in errors.
LoweKeyFile parse_lowe_keys(std::string_view text, const std::string& path,
                            const LoweReadOptions& options = {});

// The bytes of a `.key` or `.key.gz` file: gunzipped when they start with 1F 8B, then parsed.
LoweKeyFile read_lowe_keys_bytes(std::string_view bytes, const std::string& path,
                                 const LoweReadOptions& options = {});

// A file. FormatError naming it when it cannot be opened.
LoweKeyFile read_lowe_keys(const std::filesystem::path& path, const LoweReadOptions& options = {});

// gzip data (one or more members) decompressed. FormatError naming `path` and the byte offset
// of corrupt data, of a stream that ends early, or where the output passes `max_bytes`.
std::string gunzip(std::string_view bytes, const std::string& path, std::uint64_t max_bytes);

// Lowe's layout: "N L", then per key "row col scale orientation" (%.2f %.2f %.2f %.3f, as his
// program prints them; `position_decimals` overrides the first three's) and the descriptor
// 20 values per line, each after a blank. Throws std::invalid_argument when descriptors does
// not hold keys.size() x descriptor_length values.
std::string format_lowe_keys(const LoweKeyFile& file, int position_decimals = 2);

// The key file of an image: `dir` / the image name with its extension replaced by ".key.gz",
// else by ".key" (the first that exists: "db/a.jpg" -> dir/db/a.key.gz); std::nullopt when
// neither exists.
std::optional<std::filesystem::path> find_lowe_key_file(const std::filesystem::path& dir,
                                                        const std::string& image_name);

}  // namespace geomloss::sfm
