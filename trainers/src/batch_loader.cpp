#include "geomloss/trainers/batch_loader.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/image_files.h"
#include "geomloss/datasets/image_header.h"
#include "geomloss/projection.h"
#include "geomloss/trainers/image_preparation.h"
#include "geomloss/util/hashing.h"

namespace geomloss::trainers {

namespace {

// A small counter-based stream: the same (key) gives the same numbers on every platform,
// unlike std::uniform_int_distribution, whose algorithm the standard leaves open.
class Stream {
 public:
  // The first number is splitmix64(splitmix64(key) + gamma).
  explicit Stream(std::uint64_t key) : bits_(util::splitmix64(key) + util::kSplitMix64Gamma) {}
  std::uint64_t next() { return bits_.next(); }
  // Uniform in [0, n) (n > 0), by the multiply-shift map (bias < n / 2^64).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(next()) * n) >> 64);
  }
  // Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  util::SplitMix64 bits_;
};

std::uint64_t key(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  using util::splitmix64;
  return splitmix64(splitmix64(splitmix64(seed) ^ a) ^ (b * 0xD6E8FEB86659FD93ull));
}

constexpr std::uint64_t kPermutationTag = 0x7065726d;  // "perm"
constexpr std::uint64_t kCropTag = 0x63726f70;         // "crop"
constexpr std::uint64_t kJitterTag = 0x6a697474;       // "jitt"

// A sample's image decoded as stored (at its camera's size when known) and resized.
std::shared_ptr<const RgbImage> decode_resized(const PoseSample& sample, int resize) {
  return std::make_shared<const RgbImage>(resize_shortest_side(
      read_rgb(sample.path, datasets::known_size(sample.intrinsics.width, sample.intrinsics.height)), resize));
}

// The batch of samples[indices[k]]: `image(i)` gives sample i's resized image and
// `corner(k, image)` the top-left corner of slot k's crop in it, `photometric(k)` its colour
// jitter (none when empty). Both BatchLoader's workers and make_batch build batches here, so the
// two agree bit for bit.
Batch assemble(const std::vector<PoseSample>& samples, std::vector<std::size_t> indices, const LoaderOptions& options,
               const std::function<std::shared_ptr<const RgbImage>(std::size_t)>& image_of,
               const std::function<std::pair<int, int>(std::int64_t, const RgbImage&)>& corner,
               const std::function<std::optional<Photometric>(std::int64_t)>& photometric) {
  Batch b;
  b.indices = std::move(indices);
  const auto n = static_cast<std::int64_t>(b.indices.size());
  const int crop = options.crop;
  b.images = torch::empty({n, 3, crop, crop}, torch::kFloat32);
  b.x = torch::empty({n, 3}, torch::kFloat32);
  b.q = torch::empty({n, 4}, torch::kFloat32);
  const bool with_points = std::any_of(b.indices.begin(), b.indices.end(),
                                       [&](std::size_t i) { return samples[i].with_points; });
  std::vector<float> points;
  std::vector<std::int64_t> offsets{0};
  std::vector<float> intrinsics;
  std::vector<double> bounds;
  auto x = b.x.accessor<float, 2>();
  auto q = b.q.accessor<float, 2>();
  for (std::int64_t k = 0; k < n; ++k) {
    const PoseSample& s = samples[b.indices[k]];
    const auto image = image_of(b.indices[k]);
    if (image->width < crop || image->height < crop) {
      throw std::runtime_error(s.path.string() + ": resized to " + std::to_string(image->width) + "x" +
                               std::to_string(image->height) + ", smaller than the " +
                               std::to_string(crop) + " crop");
    }
    const auto [x0, y0] = corner(k, *image);
    b.crops.emplace_back(x0, y0);
    const auto change = photometric(k);
    b.images[k].copy_(change ? crop_to_tensor(*image, x0, y0, crop, crop, *change)
                             : crop_to_tensor(*image, x0, y0, crop, crop));
    for (int d = 0; d < 3; ++d) x[k][d] = static_cast<float>(s.centre[d]);
    for (int d = 0; d < 4; ++d) q[k][d] = static_cast<float>(s.q[d]);
    if (with_points) {
      // The crop's intrinsics: f scales with the resize, c shifts by the crop corner.
      const sfm::PinholeIntrinsics& k_full = s.intrinsics;
      const int full_w = static_cast<int>(k_full.width), full_h = static_cast<int>(k_full.height);
      if (full_w <= 0 || full_h <= 0) throw std::runtime_error(s.name + ": camera has no image size");
      const CropGeometry g = crop_geometry(full_w, full_h, options.resize, crop, x0, y0);
      const geomloss::PinholeIntrinsics kc = crop_intrinsics(k_full, g).pinhole();
      // The rectangle a projection must fall in, in the crop's pixels: the crop, or the whole
      // resized image around it; then in the coordinates of the op's K (with K = I, the normalised
      // coordinates of the real camera), where the op tests it with the margin.
      const ReprojectionPoints& rule = options.reprojection;
      const ImageBounds pixels = rule.whole_image ? ImageBounds{-static_cast<double>(x0), static_cast<double>(image->width - x0),
                                                                -static_cast<double>(y0), static_cast<double>(image->height - y0)}
                                                  : ImageBounds::pixels(crop, crop);
      const geomloss::PinholeIntrinsics k_op = options.identity_intrinsics ? geomloss::PinholeIntrinsics{} : kc;
      const ImageBounds rectangle = options.identity_intrinsics
                                        ? ImageBounds{(pixels.u_min - kc.cx) / kc.fx, (pixels.u_max - kc.cx) / kc.fx,
                                                      (pixels.v_min - kc.cy) / kc.fy, (pixels.v_max - kc.cy) / kc.fy}
                                        : pixels;
      if (rule.by_label) {
        // Only the points the label's view of that rectangle shows, by the op's own test.
        const double centre[3] = {s.centre[0], s.centre[1], s.centre[2]};
        const double q_label[4] = {s.q[0], s.q[1], s.q[2], s.q[3]};
        const WorldToCamera<double> label = world_to_camera(centre, q_label);
        for (const auto& p : s.points) {
          const double xyz[3] = {p.x(), p.y(), p.z()};
          double uv[2];
          if (project_point(label, k_op, xyz, 1e-6, uv) && within_bounds(uv[0], uv[1], rectangle, rule.margin)) {
            points.insert(points.end(), {p.x(), p.y(), p.z()});
          }
        }
      } else {
        for (const auto& p : s.points) points.insert(points.end(), {p.x(), p.y(), p.z()});
      }
      offsets.push_back(static_cast<std::int64_t>(points.size() / 3));
      const ImageBounds clip = rule.by_prediction ? rectangle : ImageBounds{};
      if (options.identity_intrinsics) {
        intrinsics.insert(intrinsics.end(), {1.f, 1.f, 0.f, 0.f});
      } else {
        intrinsics.insert(intrinsics.end(), {static_cast<float>(kc.fx), static_cast<float>(kc.fy),
                                             static_cast<float>(kc.cx), static_cast<float>(kc.cy)});
      }
      bounds.insert(bounds.end(), {clip.u_min, clip.u_max, clip.v_min, clip.v_max});
    }
  }
  if (with_points) {
    const auto p = static_cast<std::int64_t>(points.size() / 3);
    b.points = torch::from_blob(points.data(), {p, 3}, torch::kFloat32).clone();
    b.offsets = torch::from_blob(offsets.data(), {n + 1}, torch::kInt64).clone();
    b.intrinsics = torch::from_blob(intrinsics.data(), {n, 4}, torch::kFloat32).clone();
    b.image_bounds = torch::from_blob(bounds.data(), {n, 4}, torch::kFloat64).clone();
  }
  return b;
}

}  // namespace

struct BatchLoader::State {
  std::vector<PoseSample> samples;
  LoaderOptions options;

  // Resized-image cache.
  std::mutex cache_mutex;
  std::vector<std::shared_ptr<const RgbImage>> cache;
  std::size_t cache_bytes = 0;

  // Prefetching.
  struct Slot {
    bool ready = false;
    Batch batch;
    std::exception_ptr error;
  };
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::int64_t, Slot> slots;
  std::deque<std::int64_t> jobs;
  bool stopping = false;
  std::vector<std::thread> workers;

  std::int64_t num_batches() const {  // -1: unbounded (training)
    if (options.shuffle) return -1;
    const auto n = static_cast<std::int64_t>(samples.size());
    return (n + options.batch - 1) / options.batch;
  }

  std::shared_ptr<const RgbImage> resized(std::size_t index) {
    {
      std::lock_guard<std::mutex> lock(cache_mutex);
      if (cache[index]) return cache[index];
    }
    auto image = decode_resized(samples[index], options.resize);
    const std::size_t bytes = image->rgb.size();
    std::lock_guard<std::mutex> lock(cache_mutex);
    if (!cache[index] && cache_bytes + bytes <= options.cache_mib * (std::size_t{1} << 20)) {
      cache[index] = image;
      cache_bytes += bytes;
    }
    return image;
  }

  SlotRange shard;      // this process's slots of every batch (all of them unless data-parallel)

  std::vector<std::size_t> indices(std::int64_t iteration) const {
    if (options.shuffle) {
      const auto global = training_indices(samples.size(), options.batch, options.seed, iteration);
      return {global.begin() + shard.begin, global.begin() + shard.end};
    }
    std::vector<std::size_t> out;
    const std::size_t begin = static_cast<std::size_t>(iteration) * options.batch;
    for (std::size_t i = begin; i < std::min(samples.size(), begin + options.batch); ++i) out.push_back(i);
    return out;
  }

  Batch build(std::int64_t iteration) {
    auto slots = indices(iteration);
    if (slots.empty()) throw std::out_of_range("BatchLoader: no batch " + std::to_string(iteration));
    Batch b = assemble(
        samples, std::move(slots), options, [this](std::size_t i) { return resized(i); },
        [&](std::int64_t k, const RgbImage& image) -> std::pair<int, int> {
          const int crop = options.crop;
          if (!options.random_crop) return {(image.width - crop) / 2, (image.height - crop) / 2};
          // Keyed by the slot in the global batch, so a shard draws the crops the whole batch would.
          Stream stream(key(options.seed ^ kCropTag, static_cast<std::uint64_t>(iteration),
                            static_cast<std::uint64_t>(shard.begin + k)));
          const int x0 = static_cast<int>(stream.below(static_cast<std::uint64_t>(image.width - crop) + 1));
          const int y0 = static_cast<int>(stream.below(static_cast<std::uint64_t>(image.height - crop) + 1));
          return {x0, y0};
        },
        [&](std::int64_t k) -> std::optional<Photometric> {
          if (!options.random_crop || !(options.color_jitter > 0)) return std::nullopt;
          Stream stream(key(options.seed ^ kJitterTag, static_cast<std::uint64_t>(iteration),
                            static_cast<std::uint64_t>(shard.begin + k)));
          double u[5];
          for (double& x : u) x = stream.uniform();
          return photometric_from_uniforms(options.color_jitter, u);
        });
    b.iteration = iteration;
    return b;
  }

  void work() {
    for (;;) {
      std::int64_t it;
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait(lock, [&] { return stopping || !jobs.empty(); });
        if (stopping) return;
        it = jobs.front();
        jobs.pop_front();
      }
      Slot done;
      try {
        done.batch = build(it);
      } catch (...) {
        done.error = std::current_exception();
      }
      done.ready = true;
      {
        std::lock_guard<std::mutex> lock(mutex);
        auto found = slots.find(it);
        if (found != slots.end()) found->second = std::move(done);
      }
      cv.notify_all();
    }
  }

  void schedule(std::int64_t it) {  // mutex held
    const auto total = num_batches();
    if (it < 0 || (total >= 0 && it >= total) || slots.count(it)) return;
    slots[it];
    jobs.push_back(it);
  }
};

BatchLoader::BatchLoader(std::vector<PoseSample> samples, LoaderOptions options)
    : state_(std::make_unique<State>()) {
  if (samples.empty()) throw std::invalid_argument("BatchLoader: no samples");
  if (options.batch <= 0) throw std::invalid_argument("BatchLoader: batch must be positive");
  if (options.crop <= 0 || options.resize < options.crop) {
    throw std::invalid_argument("BatchLoader: --resize (" + std::to_string(options.resize) +
                                ") must be at least --crop (" + std::to_string(options.crop) + ")");
  }
  if (options.shuffle && static_cast<std::size_t>(options.batch) > samples.size()) {
    throw std::invalid_argument("BatchLoader: batch " + std::to_string(options.batch) + " is larger than the " +
                                std::to_string(samples.size()) + " training images");
  }
  if (options.shards > 1 && !options.shuffle) {
    throw std::invalid_argument("BatchLoader: only training batches (shuffle) are split into shards");
  }
  state_->shard = options.shuffle ? batch_shard(options.batch, options.shards, options.shard) : SlotRange{0, options.batch};
  state_->samples = std::move(samples);
  state_->options = options;
  state_->cache.resize(state_->samples.size());
  const int workers = std::max(1, options.workers);
  for (int i = 0; i < workers; ++i) state_->workers.emplace_back([s = state_.get()] { s->work(); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stopping = true;
  }
  state_->cv.notify_all();
  for (auto& t : state_->workers) t.join();
}

Batch BatchLoader::get(std::int64_t iteration) {
  State& s = *state_;
  std::unique_lock<std::mutex> lock(s.mutex);
  // Batches before this one will not be asked for again in the usual order: drop the ready
  // ones (in-flight ones are dropped when they finish).
  for (auto it = s.slots.begin(); it != s.slots.end() && it->first < iteration;) {
    it = it->second.ready ? s.slots.erase(it) : std::next(it);
  }
  for (std::int64_t k = 0; k <= std::max(0, s.options.prefetch); ++k) s.schedule(iteration + k);
  if (!s.slots.count(iteration)) throw std::out_of_range("BatchLoader: no batch " + std::to_string(iteration));
  s.cv.notify_all();
  s.cv.wait(lock, [&] { return s.slots.at(iteration).ready; });
  State::Slot slot = std::move(s.slots.at(iteration));
  s.slots.erase(iteration);
  if (slot.error) std::rethrow_exception(slot.error);
  return std::move(slot.batch);
}

std::int64_t BatchLoader::batches_per_epoch() const {
  const auto n = static_cast<std::int64_t>(state_->samples.size());
  return state_->options.shuffle ? n / state_->options.batch : state_->num_batches();
}

const std::vector<PoseSample>& BatchLoader::samples() const { return state_->samples; }
const LoaderOptions& BatchLoader::options() const { return state_->options; }

SlotRange batch_shard(int batch, int shards, int shard) {
  if (shards < 1 || shard < 0 || shard >= shards || batch < shards) {
    throw std::invalid_argument("batch_shard: shard " + std::to_string(shard) + " of " + std::to_string(shards) +
                                " of a batch of " + std::to_string(batch) +
                                " (expected 0 <= shard < shards <= batch: every rank needs at least one image)");
  }
  const int base = batch / shards, extra = batch % shards;
  const int begin = shard * base + std::min(shard, extra);
  return {begin, begin + base + (shard < extra ? 1 : 0)};
}

std::vector<std::size_t> BatchLoader::training_indices(std::size_t num_samples, int batch,
                                                       std::uint64_t seed, std::int64_t iteration) {
  if (batch <= 0 || num_samples < static_cast<std::size_t>(batch)) {
    throw std::invalid_argument("training_indices: batch must be in [1, number of samples]");
  }
  const std::int64_t per_epoch = static_cast<std::int64_t>(num_samples) / batch;
  const std::int64_t epoch = iteration / per_epoch;
  const std::int64_t within = iteration % per_epoch;
  std::vector<std::size_t> perm(num_samples);
  for (std::size_t i = 0; i < num_samples; ++i) perm[i] = i;
  Stream stream(key(seed ^ kPermutationTag, static_cast<std::uint64_t>(epoch)));
  for (std::size_t i = num_samples - 1; i > 0; --i) std::swap(perm[i], perm[stream.below(i + 1)]);
  return {perm.begin() + within * batch, perm.begin() + (within + 1) * batch};
}

Batch make_batch(const std::vector<PoseSample>& samples, const std::vector<std::size_t>& indices,
                 const std::vector<std::pair<int, int>>& corners, const LoaderOptions& options) {
  if (indices.size() != corners.size()) {
    throw std::invalid_argument("make_batch: " + std::to_string(indices.size()) + " indices but " +
                                std::to_string(corners.size()) + " crop corners");
  }
  if (indices.empty()) throw std::invalid_argument("make_batch: no samples");
  for (std::size_t i : indices) {
    if (i >= samples.size()) {
      throw std::invalid_argument("make_batch: sample " + std::to_string(i) + " of " + std::to_string(samples.size()));
    }
  }
  return assemble(
      samples, indices, options, [&](std::size_t i) { return decode_resized(samples[i], options.resize); },
      [&](std::int64_t k, const RgbImage& image) {
        const auto [x0, y0] = corners[static_cast<std::size_t>(k)];
        if (x0 < 0 || y0 < 0 || x0 + options.crop > image.width || y0 + options.crop > image.height) {
          throw std::invalid_argument(samples[indices[k]].path.string() + ": the " + std::to_string(options.crop) +
                                      " crop at (" + std::to_string(x0) + ", " + std::to_string(y0) +
                                      ") leaves the image resized to " + std::to_string(image.width) + "x" +
                                      std::to_string(image.height));
        }
        return corners[static_cast<std::size_t>(k)];
      },
      [](std::int64_t) { return std::optional<Photometric>(); });
}

std::pair<int, int> resized_size(const PoseSample& sample, int resize) {
  std::uint64_t w = sample.intrinsics.width, h = sample.intrinsics.height;
  if (w == 0 || h == 0) {
    const auto size = datasets::read_image_size(sample.path);
    if (!size) throw sfm::FormatError(sample.path.string(), "not a readable PNG or JPEG file");
    std::tie(w, h) = *size;
  }
  const CropGeometry g = resize_geometry(static_cast<int>(w), static_cast<int>(h), resize);
  return {g.resized_width, g.resized_height};
}

}  // namespace geomloss::trainers
