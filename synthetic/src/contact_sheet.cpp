#include "geomloss/synthetic/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace geomloss::synthetic {

RgbImage contact_sheet(const std::vector<RgbImage>& images, int columns, int gap, int min_cell_width) {
  if (images.empty()) throw std::invalid_argument("contact_sheet: no images");
  columns = std::max(1, std::min(columns, static_cast<int>(images.size())));
  gap = std::max(0, gap);
  int cell_w = 0, cell_h = 0;
  for (const auto& im : images) {
    cell_w = std::max(cell_w, im.width);
    cell_h = std::max(cell_h, im.height);
  }
  const int factor = min_cell_width > cell_w ? (min_cell_width + cell_w - 1) / cell_w : 1;
  cell_w *= factor;
  cell_h *= factor;
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  RgbImage sheet(columns * cell_w + (columns + 1) * gap, rows * cell_h + (rows + 1) * gap);
  std::fill(sheet.rgb.begin(), sheet.rgb.end(), static_cast<std::uint8_t>(40));
  for (std::size_t k = 0; k < images.size(); ++k) {
    const RgbImage& im = images[k];
    const int x0 = gap + static_cast<int>(k % columns) * (cell_w + gap);
    const int y0 = gap + static_cast<int>(k / columns) * (cell_h + gap);
    for (int y = 0; y < im.height * factor; ++y) {
      for (int x = 0; x < im.width * factor; ++x) {
        const std::uint8_t* s = im.pixel(x / factor, y / factor);
        std::uint8_t* d = sheet.pixel(x0 + x, y0 + y);
        d[0] = s[0];
        d[1] = s[1];
        d[2] = s[2];
      }
    }
  }
  return sheet;
}

RgbImage depth_preview(const Render& render) {
  RgbImage out(render.width, render.height);
  float lo = std::numeric_limits<float>::infinity();
  for (float d : render.depth) {
    if (d > 0 && std::isfinite(d)) lo = std::min(lo, d);
  }
  if (!std::isfinite(lo)) lo = 1;
  for (int y = 0; y < render.height; ++y) {
    for (int x = 0; x < render.width; ++x) {
      const float d = render.depth_at(x, y);
      std::uint8_t* p = out.pixel(x, y);
      if (!std::isfinite(d) || !(d > 0)) {
        p[0] = p[1] = p[2] = 0;
        continue;
      }
      const float v = std::clamp(std::sqrt(lo / d), 0.0f, 1.0f);
      const auto g = static_cast<std::uint8_t>(std::lround(30 + 225 * v));
      if (render.surface_at(x, y) >= kOccluderIdBase) {
        p[0] = g;
        p[1] = static_cast<std::uint8_t>(g / 4);
        p[2] = static_cast<std::uint8_t>(g / 4);
      } else {
        p[0] = p[1] = p[2] = g;
      }
    }
  }
  return out;
}

RgbImage mark_points(const RgbImage& image, const std::vector<Eigen::Vector2d>& uv,
                     const std::array<std::uint8_t, 3>& colour) {
  RgbImage out = image;
  for (const auto& p : uv) {
    const int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y()));
    for (int k = -1; k <= 1; ++k) {
      const int xs[2] = {cx + k, cx}, ys[2] = {cy, cy + k};
      for (int m = 0; m < 2; ++m) {
        if (xs[m] < 0 || ys[m] < 0 || xs[m] >= out.width || ys[m] >= out.height) continue;
        std::uint8_t* d = out.pixel(xs[m], ys[m]);
        d[0] = colour[0];
        d[1] = colour[1];
        d[2] = colour[2];
      }
    }
  }
  return out;
}

void write_png(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw std::runtime_error("write_png: " + path + ": the image is empty or its buffer has the wrong size");
  }
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    auto* row = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* s = image.pixel(x, y);
      row[3 * x] = s[2];
      row[3 * x + 1] = s[1];
      row[3 * x + 2] = s[0];
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("write_png: " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("write_png: " + path + ": could not write the file");
}

}  // namespace geomloss::synthetic
