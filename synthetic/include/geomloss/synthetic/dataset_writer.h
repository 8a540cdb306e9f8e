// A rendered synthetic world as the canonical dataset directory (geomloss/datasets/dataset.h,
// docs/formats.md "Synthetic datasets"), what `geomloss synth` writes:
//
//   DIR/images/<sequence>/frameNNNNN.png   8-bit RGB renders (NNNNN: position in the sequence)
//   DIR/model/                             COLMAP binary model, world frame of the preset
//   DIR/train.txt, DIR/test.txt            training sequences' images, test sequences' images
//   DIR/metadata.json                      source_format "synthetic", units "metres", notes
//   DIR/preview.png                        optional contact sheet
//
// The model: one PINHOLE camera (id 1: fx, fy, cx, cy of the renders); image id
// frame.index + 1 at the frame's label pose (the middle of the exposure); its observations
// are the exactly visible scene points (visibility.h) at their exact projections, in COLMAP's
// pixel convention (the top-left pixel's centre is (0.5, 0.5), the renderer's too), ordered
// by point index, with point3D id = point index + 1. Points no image observes are dropped
// (counted in skipped["point never observed"]); a point's colour is its texture colour and
// its error 0.
//
// Deterministic: the same dataset and options give the same bytes in every file, whatever
// the number of threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/types.h"
#include "geomloss/synthetic/visibility.h"

namespace geomloss::synthetic {

struct DatasetWriterOptions {
  // Size and intrinsics of the renders (the model's PINHOLE camera). width or height 0:
  // the dataset's own camera.
  Camera camera{0, 0};
  // Nuisances, noise, blur and the noise seed. render.threads is the number of workers for
  // the whole job (<= 0: all cores); it does not change any byte.
  RenderOptions render;
  VisibilityOptions visibility;
  // Replace a dataset already in DIR. Only files this writer makes are removed
  // (images/<train|test>_K/frameNNNNN.png, preview.png; write_dataset replaces the rest).
  bool overwrite = false;
  // > 0: DIR/preview.png, a contact sheet of this many renders spread over all frames.
  int preview_images = 0;
  // metadata.json's source_path; empty: "synthetic:" + dataset name.
  std::string source_path;
  // Extra notes for metadata.json (e.g. preset, seed); they replace the writer's own notes
  // of the same key.
  std::map<std::string, std::string> notes;
  // Called after each image is written with (images done, total images), from the worker
  // threads but never two calls at once.
  std::function<void(std::size_t, std::size_t)> progress;
};

// The image name of the frame at `position` in `sequence`: "<sequence.name>/frameNNNNN.png".
std::string frame_image_name(const Sequence& sequence, std::size_t position);

// One frame after rendering: what the model needs of it.
struct RenderedFrame {
  Frame frame;
  std::string name;  // image name (relative to DIR/images)
  bool test = false;
  std::vector<Observation> observations;  // visible points, ordered by point index
};

// The COLMAP scene, the split (frame order) and the metadata (source_format, units,
// images_dir "images", skipped, the writer's notes) of rendered frames, as described above.
// std::invalid_argument for a negative or repeated frame index, an observation naming a
// point outside ds.points, or a camera without a positive size.
datasets::ImportedScene make_sfm_scene(const SyntheticDataset& ds, const Camera& camera,
                                  const std::vector<RenderedFrame>& frames);

struct WrittenSyntheticDataset {
  datasets::DatasetMetadata metadata;  // as written to metadata.json
  std::size_t images = 0;
  double render_seconds = 0;      // wall time of rendering, visibility and PNG writing
  std::filesystem::path preview;  // DIR/preview.png, or empty
};

// Renders every frame of every sequence of `ds` (training sequences to train.txt, test ones
// to test.txt; sequences without frames are left out) and writes DIR. Throws
// std::runtime_error when DIR already holds a dataset or images and !overwrite (before
// rendering anything), or a file cannot be written; std::invalid_argument when no training
// frame is left, or as make_sfm_scene.
WrittenSyntheticDataset write_synthetic_dataset(const std::filesystem::path& dir,
                                                const SyntheticDataset& ds,
                                                const DatasetWriterOptions& options = {});

// "lighting, noise, motion blur, occluders" (the ones on), or "none".
std::string nuisance_summary(const Nuisances& nuisances);

}  // namespace geomloss::synthetic
