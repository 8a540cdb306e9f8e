#include "geomloss/trainers/image_preparation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geomloss/datasets/image_files.h"
#include <opencv2/imgproc.hpp>

namespace geomloss::trainers {

// --- geometry -------------------------------------------------------------------------------

CropGeometry resize_geometry(int width, int height, int shortest) {
  if (width <= 0 || height <= 0 || shortest <= 0) {
    throw std::invalid_argument("resize_geometry: sizes must be positive (image " +
                                std::to_string(width) + "x" + std::to_string(height) +
                                ", shortest side " + std::to_string(shortest) + ")");
  }
  CropGeometry g;
  const double s = static_cast<double>(shortest) / std::min(width, height);
  if (width <= height) {
    g.resized_width = shortest;
    g.resized_height = std::max(1, static_cast<int>(std::lround(height * s)));
  } else {
    g.resized_height = shortest;
    g.resized_width = std::max(1, static_cast<int>(std::lround(width * s)));
  }
  // Per axis: the rounded side makes the two scales differ slightly, and pixels follow
  // the side lengths (cv::resize maps pixel centres by dst / src on each axis).
  g.scale_x = static_cast<double>(g.resized_width) / width;
  g.scale_y = static_cast<double>(g.resized_height) / height;
  g.crop_width = g.resized_width;
  g.crop_height = g.resized_height;
  return g;
}

CropGeometry crop_geometry(int width, int height, int shortest, int crop, int x0, int y0) {
  CropGeometry g = resize_geometry(width, height, shortest);
  if (crop <= 0 || x0 < 0 || y0 < 0 || x0 + crop > g.resized_width || y0 + crop > g.resized_height) {
    throw std::invalid_argument("crop " + std::to_string(crop) + "x" + std::to_string(crop) + " at (" +
                                std::to_string(x0) + ", " + std::to_string(y0) +
                                ") does not fit the resized image " + std::to_string(g.resized_width) +
                                "x" + std::to_string(g.resized_height));
  }
  g.x0 = x0;
  g.y0 = y0;
  g.crop_width = crop;
  g.crop_height = crop;
  return g;
}

CropGeometry centre_crop_geometry(int width, int height, int shortest, int crop) {
  const CropGeometry r = resize_geometry(width, height, shortest);
  return crop_geometry(width, height, shortest, crop, (r.resized_width - crop) / 2,
                       (r.resized_height - crop) / 2);
}

sfm::PinholeIntrinsics crop_intrinsics(const sfm::PinholeIntrinsics& k, const CropGeometry& g) {
  sfm::PinholeIntrinsics out;
  out.fx = k.fx * g.scale_x;
  out.fy = k.fy * g.scale_y;
  out.cx = k.cx * g.scale_x - g.x0;
  out.cy = k.cy * g.scale_y - g.y0;
  out.width = static_cast<std::uint64_t>(g.crop_width);
  out.height = static_cast<std::uint64_t>(g.crop_height);
  return out;
}

// --- pixels ---------------------------------------------------------------------------------

RgbImage read_rgb(const std::filesystem::path& path, const std::optional<datasets::ImageSize>& expected) {
  const cv::Mat bgr = datasets::decode_image(path, datasets::ImageColour::kBgr, expected);
  RgbImage out;
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.rgb.resize(static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

RgbImage resize_shortest_side(const RgbImage& image, int shortest) {
  const CropGeometry g = resize_geometry(image.width, image.height, shortest);
  RgbImage out;
  out.width = g.resized_width;
  out.height = g.resized_height;
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat dst(out.height, out.width, CV_8UC3, out.rgb.data());
  if (out.width == image.width && out.height == image.height) {
    src.copyTo(dst);
  } else {
    const bool shrink = out.width < image.width;
    cv::resize(src, dst, dst.size(), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  return out;
}

namespace {

// A value per byte for each channel: a crop's pixels go through these tables.
using ChannelTables = std::array<std::array<float, 256>, 3>;

torch::Tensor crop_through(const RgbImage& image, int x0, int y0, int w, int h, const ChannelTables& table) {
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > image.width || y0 + h > image.height) {
    throw std::invalid_argument("crop_to_tensor: crop " + std::to_string(w) + "x" + std::to_string(h) +
                                " at (" + std::to_string(x0) + ", " + std::to_string(y0) +
                                ") leaves the " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " image");
  }
  auto out = torch::empty({3, h, w}, torch::kFloat32);
  float* r = out.data_ptr<float>();
  float* g = r + static_cast<std::size_t>(w) * h;
  float* b = g + static_cast<std::size_t>(w) * h;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = image.rgb.data() + (static_cast<std::size_t>(y0 + y) * image.width + x0) * 3;
    for (int x = 0; x < w; ++x, row += 3) {
      *r++ = table[0][row[0]];
      *g++ = table[1][row[1]];
      *b++ = table[2][row[2]];
    }
  }
  return out;
}

// Byte p on the network's scale, p / 127.5 - 1.
float unit_scale(int p) {
  constexpr float kScale = 1.0f / 127.5f;
  return static_cast<float>(p) * kScale - 1.0f;
}

// One channel's value v in [-1, 1] after gain (gain * cast[c]) and gamma.
float photometric_value(float v, double gain, double gamma) {
  const double unit = std::clamp(0.5 * (v + 1.0), 0.0, 1.0);
  return static_cast<float>(2 * std::min(1.0, gain * std::pow(unit, gamma)) - 1);
}

}  // namespace

torch::Tensor crop_to_tensor(const RgbImage& image, int x0, int y0, int w, int h) {
  static const ChannelTables identity = [] {
    ChannelTables t{};
    for (auto& channel : t) {
      for (int p = 0; p < 256; ++p) channel[static_cast<std::size_t>(p)] = unit_scale(p);
    }
    return t;
  }();
  return crop_through(image, x0, y0, w, h, identity);
}

Photometric photometric_from_uniforms(double strength, const double (&u)[5]) {
  const double s = strength;
  Photometric p;
  p.gain = 1 + s * (2 * u[0] - 1);
  p.gamma = std::exp(s * (2 * u[1] - 1));
  for (int c = 0; c < 3; ++c) p.cast[c] = 1 + 0.4 * s * (2 * u[2 + c] - 1);
  return p;
}

torch::Tensor crop_to_tensor(const RgbImage& image, int x0, int y0, int w, int h, const Photometric& p) {
  // Pixels are bytes, so a table of 256 values per channel does the work of a pow per pixel.
  ChannelTables table;
  for (std::size_t c = 0; c < 3; ++c) {
    for (int b = 0; b < 256; ++b) {
      table[c][static_cast<std::size_t>(b)] = photometric_value(unit_scale(b), p.gain * p.cast[c], p.gamma);
    }
  }
  return crop_through(image, x0, y0, w, h, table);
}

}  // namespace geomloss::trainers
