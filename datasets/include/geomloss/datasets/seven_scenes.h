// Microsoft 7-Scenes scene folders (docs/formats.md, "7-Scenes"):
//
//   SCENE/TrainSplit.txt, SCENE/TestSplit.txt   "sequenceN" lines (N = 1, 2, ...)
//   SCENE/seq-NN/frame-XXXXXX.color.png         8-bit colour
//   SCENE/seq-NN/frame-XXXXXX.depth.png         16-bit depth in millimetres; 0 and 65535 invalid
//   SCENE/seq-NN/frame-XXXXXX.pose.txt          4x4 camera-to-world matrix [R_wc c; 0 0 0 1]
//
// Labels: Image::q = the unit quaternion (w >= 0) of R_wc^T (world to camera), centre = the
// translation column. The matrix must be a rotation to 1e-2 (|R^T R - I|, det > 0) with
// bottom row (0 0 0 1) to 1e-6. A pose with a non-finite entry skips the frame (counted).
// Image names: "seq-NN/frame-XXXXXX.color.png". One PINHOLE camera (fx, fy, cx, cy, width,
// height from the options; default 585, 585, 320, 240, 640 x 480). Pixels are COLMAP's: the
// depth pixel of index (u, v) has its centre at (u + 0.5, v + 0.5).
//
// Geometry: every frame_stride-th frame (by sorted name, from the first) of each TRAINING
// sequence back-projects every pixel_stride-th valid depth pixel (rows and columns) to the
// world; samples are pooled in a voxel grid of voxel_size metres (cells floor(g / voxel)),
// one point per cell with at least min_voxel_samples samples, at the mean of its samples,
// coloured by the mean colour of those pixels in the colour image (the same pixel index: 7-Scenes'
// colour and depth are not registered, so colours are approximate). Point ids are 1.. in the
// order of the cell indices (x, then y, then z), so the result is independent of threads.
//
// Visibility (written as COLMAP observations and tracks, so compute_visibility() serves
// 7-Scenes as any SfM model): a point is observed in an image, train or test, when it
// projects inside the image in front of the camera and its camera depth z agrees with the
// image's own depth map at that pixel, |z - d| <= depth_tolerance (visible, not occluded).
// At most max_observations_per_image per image are kept, chosen by visibility_rank(seed,
// image id, point id) (visibility.h). Observation pixels are the projections; a frame
// without a depth image has none (counted in notes).
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/depth_options.h"

namespace geomloss::datasets {

struct SevenScenesOptions : DepthGeometryOptions {
  double fx = 585, fy = 585, cx = 320, cy = 240;
  std::uint64_t width = 640, height = 480;
  std::string images_dir;            // metadata.images_dir; empty: the scene folder (absolute)
};

struct SevenScenesSplitEntry {
  int sequence = 0;        // "sequence3" -> 3, the folder seq-03
  std::uint64_t line = 0;  // 1-based line in the split file
};

// The sequences of a split file: "sequenceN" lines (case-insensitive "sequence", blanks
// around it allowed, blank lines skipped). FormatError naming the line for anything else, or
// a sequence listed twice.
std::vector<SevenScenesSplitEntry> read_seven_scenes_split(std::istream& in, const std::string& path);

// A pose.txt: 4 rows of 4 numbers (nan/inf allowed: check allFinite()). FormatError naming
// the line for bad numbers or a wrong shape.
Eigen::Matrix4d read_seven_scenes_pose(std::istream& in, const std::string& path);

// q (w >= 0) and t of a finite camera-to-world matrix; FormatError(path) when it is not a
// rigid transform (see above).
void set_pose_from_camera_to_world(const Eigen::Matrix4d& camera_to_world, const std::string& path,
                                   sfm::Image* image);

// The scene folder. FormatError for missing split files, a split naming a missing
// sequence folder, a sequence in both splits, bad pose files, depth images that are not
// 16-bit or not width x height; sequence folders in no split and frames without a pose
// or colour image are counted in metadata.skipped.
ImportedScene read_seven_scenes(const std::filesystem::path& folder,
                                const SevenScenesOptions& options = {});

}  // namespace geomloss::datasets
