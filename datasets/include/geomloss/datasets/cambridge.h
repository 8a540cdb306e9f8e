// Cambridge Landmarks (Kendall et al., ICCV 2015) scene folders (docs/formats.md,
// "Cambridge Landmarks"):
//
//   SCENE/dataset_train.txt, SCENE/dataset_test.txt   pose labels
//   SCENE/reconstruction.nvm                         VisualSFM model (geometry; optional)
//   SCENE/seqN/frameNNNNN.png                        images
//
// Label files: a title line starting "Visual Landmark Dataset", then any blank lines and
// the column header line ("ImageFile, Camera Position [X Y Z W P Q R]"), then one line per
// image: "ImageFile X Y Z W P Q R" = the camera CENTRE (X, Y, Z) and the world-to-camera
// Hamilton quaternion (W, P, Q, R) = (w, x, y, z), both in the NVM frame. The file name is
// everything before the last seven numbers (it may hold blanks). CRLF and a missing final
// newline are accepted. q is kept as written (not normalised, not moved to w >= 0); a zero q
// is an error. A centre field may be "nan"/"inf": the line is then skipped as non-finite.
//
// Names (cambridge_image_name): backslashes become '/', a drive letter ("D:") is dropped,
// empty and "." components are dropped. When a component before the file equals the scene
// folder's name (ASCII case-insensitive), the name is what follows its last occurrence
// ("D:/x/PoseNet_Dataset/KingsCollege/seq7/frame00030.png" -> "seq7/frame00030.png");
// otherwise an absolute path keeps its last two components (Cambridge's seqN/file layout)
// and a relative path is kept whole. ".." is rejected.
//
// Outliers: over all finite centres of both files, m = the coordinate-wise (lower) median,
// d_i = |c_i - m|, d_med = the (lower) median of d_i. A centre with d_i > outlier_factor *
// d_med (default 1e4) is an outlier and its image is excluded (GreatCourt's |x| ~ 3e9 line);
// when d_med = 0 nothing is an outlier. Every exclusion is counted in metadata.skipped and
// listed in details.
//
// Geometry (when reconstruction.nvm exists): the first model of the NVM file (VisualSFM's
// largest), read with NvmMeasurementOrigin::kPrincipalPoint. NVM images are matched to
// labels by stem (the normalised name without its extension: NVM names end .jpg, the
// files .png). A labelled image takes the label's q and centre, and the matched NVM image's
// camera (SIMPLE_RADIAL) and observations. The principal point NVM lacks is (w/2, h/2) with
// (w, h) read from the PNG's header when the file exists, else default_width x
// default_height (1920 x 1080, the size of Cambridge's frames). NVM images without a label
// and points without an observation in a labelled image are left out (counted). A labelled
// image without an NVM match gets a SIMPLE_PINHOLE camera of its size with focal
// fallback_focal, or the median NVM focal, or the image width (noted as an assumption).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geomloss/datasets/dataset.h"

namespace geomloss::datasets {

struct CambridgeLabel {
  std::string file;    // the ImageFile field as written
  std::string name;    // cambridge_image_name(file, scene_name)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::array<double, 4> q = {1, 0, 0, 0};
  bool finite = true;  // false when a centre coordinate is nan/inf
  std::uint64_t line = 0;
};

struct CambridgeLabelFile {
  std::string path;
  std::vector<CambridgeLabel> labels;  // in file order
};

// The normalised image name of a label or NVM file field (see above). FormatError-free:
// throws std::invalid_argument for an empty result or a ".." component.
std::string cambridge_image_name(std::string_view file, std::string_view scene_name);

// The name without the extension of its last component ("seq1/frame1.png" -> "seq1/frame1").
std::string cambridge_stem(std::string_view name);

// A label file. FormatError naming the file and line: no title line, fewer than 8 fields,
// bad numbers, a zero quaternion, an empty or unusable name, a name listed twice.
CambridgeLabelFile read_cambridge_labels(std::istream& in, const std::string& path,
                                         std::string_view scene_name = {});
CambridgeLabelFile read_cambridge_labels(const std::filesystem::path& path,
                                         std::string_view scene_name = {});

// true for each centre that is an outlier under the rule above.
std::vector<bool> cambridge_outliers(const std::vector<Eigen::Vector3d>& centres,
                                     double outlier_factor = 1e4);

struct CambridgeOptions {
  std::uint64_t default_width = 1920;
  std::uint64_t default_height = 1080;
  double fallback_focal = 0;      // 0: the median NVM focal, else the image width
  double outlier_factor = 1e4;
  bool use_nvm = true;            // read SCENE/reconstruction.nvm when it exists
  std::string images_dir;         // metadata.images_dir; empty: the scene folder (absolute)
};

// The scene folder. FormatError for a missing label file, bad label lines, an image in
// both files (naming the test file's line), and NVM errors; outliers and non-finite
// centres are excluded and reported (metadata.skipped, details).
ImportedScene read_cambridge_scene(const std::filesystem::path& folder,
                                   const CambridgeOptions& options = {});

}  // namespace geomloss::datasets
