// Bundler v0.3 bundle.out (+ list.txt), read into Scene in COLMAP's frame (docs/formats.md).
//
// bundle.out (fields separated by any run of spaces or TABs; CRLF allowed; blank lines
// skipped):
//   # Bundle file v0.3
//   num_cameras num_points
//   per camera, 5 lines: f k1 k2 / R row 1 / R row 2 / R row 3 / t
//   per point, 3 lines:  x y z / r g b / n (camera key x y)*n
// A camera whose 15 numbers are all 0 is unregistered. Bundler's camera looks down -z with
// y up, and projects P = R X + t, p = -P / P.z, pixel = f (1 + k1 |p|^2 + k2 |p|^4) p, with
// pixels relative to the image centre, y up.
//
// list.txt: one line per camera of bundle.out, in order: "name" or "name 0 focal" (Bundler's
// EXIF focal guess). The name is the line without a trailing "<integer> <number>" pair, so
// it may hold blanks.
//
// Conversion:
//   - Camera index i (0-based) of bundle.out becomes Image i+1 and Camera i+1 when it is
//     registered. An unregistered camera gets neither (its pose is not made up); it is listed
//     in BundlerModel::unregistered (index and name).
//   - COLMAP's frame: R_colmap = diag(1, -1, -1) R, t_colmap = diag(1, -1, -1) t (rows 2, 3 of
//     R and t_y, t_z negated). Image::q = the unit quaternion (w >= 0) of R_colmap, Image::t =
//     t_colmap as read. R must be a rotation to 1e-3 (|R R^T - I|, det > 0).
//   - Camera model RADIAL (f, cx, cy, k1, k2): |p| is the same in both frames, so Bundler's
//     distortion is COLMAP's RADIAL distortion exactly.
//   - Principal point: (w/2, h/2) when options.image_sizes has the image's name (width and
//     height are set too); else (0, 0) with width = height = 0, and the image is listed in
//     BundlerModel::images_without_principal_point.
//   - Observations (x, y) become Point2D::xy = (cx + x, cy - y): COLMAP pixels when the size is
//     known, else centred coordinates with y down (matching the camera's principal point 0).
//     They are appended to their image's points2D in file order; BundlerModel::keys keeps
//     each one's Bundler key (feature index).
//   - Point3D ids 1..num_points in file order; error = -1.
//
// Bad input throws FormatError naming the file, the line and what was expected: a wrong
// header, counts larger than the bytes left can hold (checked before anything is allocated),
// truncated records, non-numeric or non-finite numbers, a matrix that is not a rotation, a
// non-positive focal length, a colour above 255, a camera index out of range or naming an
// unregistered camera, trailing data, and a list.txt with fewer or more names than cameras.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geomloss/sfm/scene.h"

namespace geomloss::sfm {

// Image name -> (width, height) in pixels (the same alias as in nvm_io.h).
using ImageSizeMap = std::map<std::string, std::pair<std::uint64_t, std::uint64_t>>;

struct BundlerReadOptions {
  // Sizes of the images, by their list.txt name; missing names get no principal point.
  ImageSizeMap image_sizes;
};

// One line of list.txt.
struct BundlerListEntry {
  std::string name;
  std::optional<double> focal;  // the "0 focal" suffix when present
  std::uint64_t line = 0;       // 1-based line in list.txt; 0 when not read from a file
};

struct BundlerUnregistered {
  std::uint32_t index = 0;  // 0-based camera index in bundle.out
  std::string name;
};

struct BundlerModel {
  Scene scene;
  std::vector<BundlerListEntry> list;  // one entry per camera of bundle.out, in order
  std::vector<BundlerUnregistered> unregistered;
  // For every image, the Bundler key of each of its points2D (same order and length).
  std::map<image_t, std::vector<std::uint64_t>> keys;
  // Images whose principal point is unknown (set to (0, 0)): no size given.
  std::vector<image_t> images_without_principal_point;
};

// list.txt alone. Blank lines are skipped.
std::vector<BundlerListEntry> read_bundler_list(std::istream& in, const std::string& path);

// bundle.out with the names from list.txt (`list`), which must have exactly one entry per
// camera (FormatError naming list_path otherwise).
BundlerModel read_bundler(std::istream& bundle, const std::string& bundle_path,
                          std::istream& list, const std::string& list_path,
                          const BundlerReadOptions& options = {});
// bundle.out with names given by the caller (`names.size()` must equal the camera count;
// an empty vector names the images by their 0-based index, "0", "1", ...).
BundlerModel read_bundler(std::istream& bundle, const std::string& bundle_path,
                          const std::vector<std::string>& names,
                          const BundlerReadOptions& options = {});

// Files. An empty list_txt path: images named by index, as above.
BundlerModel read_bundler(const std::filesystem::path& bundle_out,
                          const std::filesystem::path& list_txt,
                          const BundlerReadOptions& options = {});

}  // namespace geomloss::sfm
