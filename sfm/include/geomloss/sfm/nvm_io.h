// VisualSFM NVM_V3 ("N-View Match") files, read into Scene in COLMAP's frame (docs/formats.md).
//
// Layout (one record a line; fields separated by any run of spaces or TABs; CRLF allowed):
//   NVM_V3 [FixedK fx cx fy cy [r]]      header; the FixedK calibration is optional
//   <model> ... <model>                  zero or more models, each:
//     N                                  camera count, then N lines
//     name f qw qx qy qz cx cy cz r 0    q rotates world into camera (w, x, y, z: as COLMAP);
//                                        (cx, cy, cz) is the CENTRE c, not t; r the radial
//                                        distortion; the name is everything before the last
//                                        10 numbers, so it may hold directories and blanks
//                                        (kept as written: VisualSFM >= 0.5.7 writes blanks
//                                        as '"', which is not undone)
//     M                                  point count, then M lines
//     x y z r g b n (img feat mx my)*n   img: 0-based camera line of this model;
//                                        feat: the feature's index in that image's key file
//   0                                    optional end of the models (COLMAP omits it), then
//   #comments and "K i1 .. iK"           the PLY section: which models have PLY files
// Blank lines between records are skipped.
//
// Conversion (per model; ids are 1-based positions in the file):
//   - Image i+1 and Camera i+1 for camera line i (NVM has one focal and distortion per image).
//     Image::q is the file's q as written (not normalised), Image::t = -R(q) c.
//   - Camera model SIMPLE_RADIAL (f, cx, cy, k) with k = -r. NVM's r is VisualSFM's
//     "normalised measurement distortion" (Multicore BA, DataInterface.h): it undistorts
//     measured points, n_u = n_d (1 + r |n_d|^2) with n = (pixel - principal point) / f,
//     while COLMAP's k distorts ideal ones, n_d = n_u (1 + k |n_u|^2). k = -r agrees to first
//     order in r |n|^2 (not exactly) and inverts COLMAP's NVM exporter, which writes r = -k.
//     With FixedK the header's fx, fy are the focal lengths (the camera line's f is not
//     used) and fx != fy gives OPENCV (fx, fy, cx, cy, k, 0, 0, 0) instead.
//   - Principal point (NVM stores none): FixedK's (cx, cy) when the header has it; else
//     (w/2, h/2) when options.image_sizes gives the image's size (width/height are set too);
//     else (0, 0) with width = height = 0, and the image is listed in
//     NvmModel::images_without_principal_point.
//   - Observations: Point2D::xy = (mx, my) + principal point for
//     NvmMeasurementOrigin::kPrincipalPoint (VisualSFM's convention, y down, the default);
//     (mx, my) unchanged for kTopLeft (COLMAP 3.8's exporter writes its pixels as they are).
//     Without a known principal point, kPrincipalPoint keeps them relative to (0, 0), which
//     the camera's principal point (0, 0) matches; kTopLeft keeps pixels that such a camera
//     does not reproduce until the caller sets the principal point.
//   - Observations are appended to their image's points2D in file order (point by point);
//     NvmModel::feature_indices keeps each one's NVM feature index.
//   - Point3D ids 1..M in file order; error = -1 (NVM has none).
//
// Bad input throws FormatError naming the file, the line and what was expected: a wrong
// header, a count larger than the bytes left can hold (checked before anything is
// allocated), a truncated list, non-numeric or non-finite numbers, a zero quaternion, a
// camera index out of range, a colour above 255, trailing data after the PLY section.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geomloss/sfm/scene.h"
#include "geomloss/sfm/scene_statistics.h"

namespace geomloss::sfm {

// Image name (exactly as the file writes it) -> (width, height) in pixels. The same alias
// is declared in bundler_io.h.
using ImageSizeMap = std::map<std::string, std::pair<std::uint64_t, std::uint64_t>>;

// What the measurements (mx, my) of an NVM file are relative to.
enum class NvmMeasurementOrigin {
  kPrincipalPoint,  // VisualSFM: relative to the principal point (the image centre), x right,
                    // y down. COLMAP pixel = (mx + cx, my + cy). The default.
  kTopLeft,         // COLMAP 3.8's `model_converter --output_type NVM`: COLMAP's own pixels
                    // (origin at the top-left corner of the image, pixel centres at +0.5).
};

struct NvmReadOptions {
  NvmMeasurementOrigin measurement_origin = NvmMeasurementOrigin::kPrincipalPoint;
  // Sizes of the images, by the name in the file; missing names get no principal point.
  ImageSizeMap image_sizes;
};

// The optional "FixedK fx cx fy cy [r]" of the header line.
struct NvmFixedK {
  double fx = 0, cx = 0, fy = 0, cy = 0;
  std::optional<double> r;  // a fifth number when the header has one (kept, not used)
};

struct NvmModel {
  Scene scene;
  // For every image, the NVM feature index of each of its points2D (same order and length).
  std::map<image_t, std::vector<std::uint64_t>> feature_indices;
  // Images whose principal point is unknown (set to (0, 0)): no FixedK and no size given.
  std::vector<image_t> images_without_principal_point;
  // The 1-based line of the model's camera count.
  std::uint64_t line = 0;
};

struct NvmFile {
  std::optional<NvmFixedK> fixed_k;
  // Every model in file order. VisualSFM writes its models largest first and may end with a
  // model of images it could not register (cameras but zero points); none are dropped.
  std::vector<NvmModel> models;
  bool has_end_marker = false;          // the "0" after the last model was present
  std::vector<std::size_t> ply_models;  // 0-based model indices listed in the PLY section

  // The index of the model with the most images (the first of equals); nullopt when empty.
  std::optional<std::size_t> largest_model() const;
};

// Reads the whole file. `path` names the stream in messages.
NvmFile read_nvm(std::istream& in, const std::string& path, const NvmReadOptions& options = {});
NvmFile read_nvm(const std::filesystem::path& path, const NvmReadOptions& options = {});

// The model an import uses: models[index], by default the first (VisualSFM's largest).
// FormatError naming the file when it has no model of that index.
NvmModel read_nvm_model(const std::filesystem::path& path, const NvmReadOptions& options = {},
                        std::size_t index = 0);

// For tests and the fuzzer: with false, point lines are read field by field only, without the
// one-pass fast path for lines of plain numbers, to check that both read every file alike.
void set_nvm_point_fast_path(bool enabled);

// compute_statistics(read_nvm_model(path, {}, index).scene) without building the Scene: the
// same parse and checks over the whole file (every model; the same FormatErrors), but only
// counters per image are kept (`geomloss inspect` on an .nvm file). The statistics do not
// depend on NvmReadOptions (principal points and sizes only move the 2-D observations).
SceneStatistics compute_nvm_statistics(std::istream& in, const std::string& path, std::size_t index = 0);
SceneStatistics compute_nvm_statistics(const std::filesystem::path& path, std::size_t index = 0);

}  // namespace geomloss::sfm
