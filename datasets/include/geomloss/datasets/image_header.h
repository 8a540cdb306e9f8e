// An image's size from its file header, without decoding the pixels (so without OpenCV): the
// importers record each photo's size, and tests check written PNGs. Decoding is image_files.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>

namespace geomloss::datasets {

// (width, height) from the header of a PNG or JPEG file; std::nullopt when the file cannot be
// opened or is neither (or its header is broken).
std::optional<std::pair<std::uint64_t, std::uint64_t>> read_image_size(const std::filesystem::path& path);

}  // namespace geomloss::datasets
