// Batches of samples for training and evaluation, built on worker threads.
//
// Determinism: the batch of iteration i (which images, which crops) is a pure function of
// (seed, i): epochs are seeded permutations, crops (and colour jitter, when on) are drawn from
// generators seeded by (seed, i, slot). So a resumed run sees exactly the batches an
// uninterrupted one would, and the number of worker threads changes nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <torch/types.h>

#include "geomloss/trainers/reprojection_points.h"
#include "geomloss/trainers/samples.h"

namespace geomloss::trainers {

struct LoaderOptions {
  int batch = 64;
  int resize = 256;
  int crop = 224;
  bool random_crop = true;     // false: centre crops, images in list order (evaluation)
  bool shuffle = true;         // random order per epoch (training)
  // With random_crop: each image's colour jitter of this strength (photometric_from_uniforms in
  // image_preparation.h; 0: none, as the paper trains).
  double color_jitter = 0;
  std::uint64_t seed = 0;
  int workers = 2;             // decoding/augmentation threads
  int prefetch = 2;            // batches prepared ahead
  // Resized images are kept in memory up to this many MiB (later ones are decoded again
  // each time they are used).
  std::size_t cache_mib = 2048;
  bool identity_intrinsics = false;  // the paper's K = I option for the reprojection loss
  // Which points go into the batch and which bounds it carries (reprojection_points.h): with
  // by_label, points whose label projection leaves the bounds (or lies behind the label camera)
  // are left out of `points`; without by_prediction, image_bounds are infinite (the op then
  // tests the depth only).
  ReprojectionPoints reprojection;
  // Data-parallel training: `batch` is the global batch and this process builds only shard
  // `shard` of `shards` of its slots (batch_shard). Crops stay keyed by the global slot, so the
  // shards of all ranks together are exactly the global batch.
  int shard = 0;
  int shards = 1;
};

// The slots [begin, end) of a global batch that shard `shard` of `shards` holds: contiguous,
// in rank order, sizes differing by at most one (the first batch % shards shards hold one
// more). std::invalid_argument unless 0 <= shard < shards <= batch.
struct SlotRange {
  int begin = 0, end = 0;
  int size() const { return end - begin; }
};
SlotRange batch_shard(int batch, int shards, int shard);

struct Batch {
  std::int64_t iteration = 0;
  std::vector<std::size_t> indices;  // into the sample list (this shard's slots only)
  torch::Tensor images;              // [B, 3, crop, crop] float32
  torch::Tensor x;                   // [B, 3] float32, label frame
  torch::Tensor q;                   // [B, 4] float32
  // Reprojection inputs in the layout of geomloss::torch_ops::reprojection_loss (defined only
  // when the samples were made with points, PoseSample::with_points; P may be 0): points
  // [P, 3], offsets [B + 1] int64, intrinsics [B, 4] (fx, fy, cx, cy of the crop, or 1, 1, 0, 0
  // with identity_intrinsics), image_bounds [B, 4] (the crop, 0 w 0 h in pixels, or with
  // LoaderOptions::reprojection.whole_image the resized image in the crop's pixel coordinates,
  // -x0 (W - x0) -y0 (H - y0); with identity_intrinsics the same rectangle in normalised
  // coordinates of its real camera, (u - cx)/fx and (v - cy)/fy, so K = I clips at the same
  // border as the pixels do; +-inf on every side when the prediction is not clipped).
  torch::Tensor points, offsets, intrinsics, image_bounds;
  // Where each image's crop lies: its top-left corner (x0, y0) in the resized image.
  std::vector<std::pair<int, int>> crops;
};

// The batch of samples[indices[k]] cropped at corners[k] (top-left, in the image resized by
// options.resize), built on the calling thread with the very code BatchLoader's workers run, so
// it equals the loader's batch of the same images and crops bit for bit (without colour jitter:
// make_batch applies none). Images are decoded each time (no cache). std::invalid_argument when the
// sizes differ, an index is out of range or a crop leaves its resized image; the errors of read_rgb
// for an unreadable image.
Batch make_batch(const std::vector<PoseSample>& samples, const std::vector<std::size_t>& indices,
                 const std::vector<std::pair<int, int>>& corners, const LoaderOptions& options);

// The size (width, height) a sample's image has after the shortest-side resize, from its
// camera's size or, when the model does not know it, the file's header (no decoding).
std::pair<int, int> resized_size(const PoseSample& sample, int resize);

// Builds batches on worker threads. Training: batch i holds positions
// [(i mod n) * B, (i mod n) * B + B) of epoch (i div n)'s permutation, n = floor(N / B)
// batches per epoch (the last partial batch of an epoch is dropped, as PyTorch's
// drop_last). Evaluation (!shuffle): batch i holds samples [i B, min(N, (i + 1) B)).
class BatchLoader {
 public:
  BatchLoader(std::vector<PoseSample> samples, LoaderOptions options);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  // The batch of `iteration`. Calls should come in increasing order (batches after it are
  // prefetched); any order works. Rethrows a worker's exception (e.g. an unreadable image).
  Batch get(std::int64_t iteration);

  std::int64_t batches_per_epoch() const;
  const std::vector<PoseSample>& samples() const;
  const LoaderOptions& options() const;

  // The sample indices of a training batch (a pure function, exposed for tests).
  static std::vector<std::size_t> training_indices(std::size_t num_samples, int batch,
                                                   std::uint64_t seed, std::int64_t iteration);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace geomloss::trainers
