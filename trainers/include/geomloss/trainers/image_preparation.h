// Preparing one image for the network (paper section 4): every image is resized so its
// shortest side is `resize` pixels, then cropped to crop x crop (random crops for training,
// the centre crop for evaluation), and its pixels scaled to [-1, 1] as an RGB [3, crop, crop]
// float tensor. The geometry is pure (no pixels), so the intrinsics of a crop follow exactly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include <torch/types.h>

#include "geomloss/sfm/camera_models.h"

namespace geomloss::trainers {

// --- image geometry (pure functions, no pixels) --------------------------------------------

// Where a crop of the resized image lies. A pixel coordinate u of the original image (COLMAP
// convention: the centre of the top-left pixel is (0.5, 0.5)) is u * scale_x - x0 in the crop.
struct CropGeometry {
  int resized_width = 0, resized_height = 0;  // after the shortest-side resize
  double scale_x = 1, scale_y = 1;            // resized / original, per axis
  int x0 = 0, y0 = 0;                         // top-left corner of the crop in the resized image
  int crop_width = 0, crop_height = 0;
};

// The resize of a width x height image whose shortest side becomes `shortest` (the other side
// rounded to the nearest pixel). std::invalid_argument for non-positive sizes.
CropGeometry resize_geometry(int width, int height, int shortest);

// The same resize followed by a crop with top-left (x0, y0). std::invalid_argument when the
// crop does not fit in the resized image.
CropGeometry crop_geometry(int width, int height, int shortest, int crop, int x0, int y0);
// The centre crop (x0 = (resized_width - crop) / 2, rounded down; same for y0).
CropGeometry centre_crop_geometry(int width, int height, int shortest, int crop);

// Intrinsics of the cropped image: f and c scale with the resize, c shifts by the crop corner.
sfm::PinholeIntrinsics crop_intrinsics(const sfm::PinholeIntrinsics& k, const CropGeometry& g);

// --- pixels ---------------------------------------------------------------------------------

// An 8-bit RGB image, row-major, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

// Reads an image file as stored (datasets/image_files.h: EXIF orientation ignored) as RGB.
// sfm::FormatError naming the file when it cannot be read or decoded, is truncated, or is not
// expected_size (width, height) when that is given.
RgbImage read_rgb(const std::filesystem::path& path,
                  const std::optional<std::pair<std::uint64_t, std::uint64_t>>& expected_size = std::nullopt);

// The shortest-side resize (area averaging when shrinking, bilinear when enlarging).
RgbImage resize_shortest_side(const RgbImage& image, int shortest);

// The crop [x0, x0 + w) x [y0, y0 + h) as a float tensor [3, h, w], channel order R, G, B,
// value p / 127.5 - 1. std::invalid_argument when the crop leaves the image.
torch::Tensor crop_to_tensor(const RgbImage& image, int x0, int y0, int w, int h);

// A photometric change of one training image (colour jitter): each channel c of a pixel with
// value v in [0, 1] becomes min(1, gain * cast[c] * v^gamma). It mimics a change of exposure,
// tone curve and white balance, so a network cannot tell sequences apart by their lighting.
struct Photometric {
  double gain = 1, gamma = 1;
  double cast[3] = {1, 1, 1};
};

// The change of `strength` s drawn from three uniform numbers in [0, 1) per parameter:
// gain in [1 - s, 1 + s], gamma = e^u with u in [-s, s], cast[c] in [1 - 0.4 s, 1 + 0.4 s]
// (s = 0.25 spans the synthetic scenes' per-sequence lighting).
Photometric photometric_from_uniforms(double strength, const double (&u)[5]);

// crop_to_tensor's crop with p applied to every pixel.
torch::Tensor crop_to_tensor(const RgbImage& image, int x0, int y0, int w, int h, const Photometric& p);

}  // namespace geomloss::trainers
