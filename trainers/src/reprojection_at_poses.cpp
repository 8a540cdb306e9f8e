#include "geomloss/trainers/reprojection_at_poses.h"

#include <map>
#include <stdexcept>

#include "geomloss/torch/ops.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/samples.h"

namespace geomloss::trainers {

ReprojectionTerms reprojection_terms(const torch::Tensor& per_image, const torch::Tensor& count,
                                     const torch::Tensor& offsets, bool over_visible) {
  ReprojectionTerms t;
  if (over_visible) {
    // Each image's sum over its used points divided by the points the batch holds for it,
    // averaged over the images that hold any: a point that leaves the predicted view stops
    // adding its error but still counts in the divisor.
    const auto held = (offsets.slice(0, 1) - offsets.slice(0, 0, -1)).to(per_image.scalar_type());
    t.numerator = (per_image * count.to(per_image.scalar_type()) / held.clamp_min(1)).sum();
    t.images = (held > 0).sum().item<double>();
  } else {
    // The mean over images that use at least one point: images whose points all left the
    // view give 0 and must not dilute the others.
    t.numerator = per_image.sum();
    t.images = (count > 0).sum().item<double>();
  }
  return t;
}

ReprojectionAtPoses reprojection_loss_at_poses(const TrainSettings& settings, const datasets::Dataset& dataset,
                                               const std::string& split, const std::vector<Prediction>& poses) {
  SampleOptions so;
  so.with_points = true;
  so.max_points_per_image = settings.points_per_image;
  so.seed = settings.seed;
  const std::vector<PoseSample> samples = make_samples(dataset, split, so);
  std::map<std::string, const Prediction*> by_name;
  for (const Prediction& p : poses) by_name[p.name] = &p;
  LoaderOptions lo;
  lo.batch = 64;
  lo.resize = settings.resize;
  lo.crop = settings.crop;
  lo.random_crop = false;
  lo.shuffle = false;
  lo.cache_mib = 0;
  lo.identity_intrinsics = settings.identity_intrinsics;
  lo.reprojection = reprojection_points_of(settings);
  BatchLoader loader(samples, lo);
  double numerator = 0, images = 0, used = 0, total = 0;
  for (std::int64_t i = 0; i < loader.batches_per_epoch(); ++i) {
    const Batch b = loader.get(i);
    const auto n = static_cast<std::int64_t>(b.indices.size());
    torch::Tensor x = torch::empty({n, 3}, torch::kFloat32), q = torch::empty({n, 4}, torch::kFloat32);
    for (std::int64_t k = 0; k < n; ++k) {
      const PoseSample& s = samples[b.indices[k]];
      const auto it = by_name.find(s.name);
      if (it == by_name.end()) throw std::invalid_argument("image '" + s.name + "' of the " + split + " split has no pose");
      for (int d = 0; d < 3; ++d) x[k][d] = static_cast<float>(it->second->centre[d]);
      for (int d = 0; d < 4; ++d) q[k][d] = static_cast<float>(it->second->q[d]);
    }
    torch::NoGradGuard no_grad;
    auto [per_image, count] = torch_ops::reprojection_loss(x, q, b.x, b.q, b.points, b.offsets, b.intrinsics,
                                                           b.image_bounds, settings.norm, settings.margin);
    const ReprojectionTerms t = reprojection_terms(per_image, count, b.offsets, lo.reprojection.over_visible);
    numerator += t.numerator.item<double>();
    images += t.images;
    used += count.sum().item<double>();
    total += static_cast<double>(b.points.size(0));
  }
  ReprojectionAtPoses r;
  r.loss = images > 0 ? numerator / images : 0;
  r.points_used = total > 0 ? used / total : 0;
  r.images = static_cast<std::size_t>(images);
  return r;
}

}  // namespace geomloss::trainers
