// The collective parts of a data-parallel training step over a Communicator (distributed.h):
// gradients summed in buckets, and rank 0's parameters and buffers copied to every rank.
// c10d's Reducer (what DistributedDataParallel uses) cannot be built from Debian's headers
// (reducer.hpp needs the distributed autograd headers libtorch-dev lacks), so the buckets are
// ours, over the process group's all-reduce.
#pragma once

#include <cstddef>
#include <vector>

#include <torch/types.h>

#include "geomloss/trainers/distributed.h"

namespace geomloss::trainers {

// PyTorch DDP's default bucket_cap_mb.
inline constexpr std::size_t kDefaultBucketBytes = std::size_t{25} << 20;

// Parameter indices grouped into buckets of at most cap_bytes, filled from the last parameter
// to the first (backward produces the last layers' gradients first, as DDP orders them). A
// parameter larger than the cap gets a bucket of its own; every index appears exactly once.
std::vector<std::vector<std::size_t>> plan_buckets(const std::vector<std::size_t>& bytes, std::size_t cap_bytes);

// Sums the gradients of a fixed list of parameters over the ranks. Each rank's loss must
// already be its share of the global loss (the global mean's numerator over the global
// count), so the sum is the global gradient. A parameter without a gradient counts as zeros
// and gets the summed gradient, so Adam steps it on every rank alike.
class GradientReducer {
 public:
  GradientReducer(Communicator& comm, std::vector<torch::Tensor> parameters,
                  std::size_t cap_bytes = kDefaultBucketBytes);

  // All buckets' all-reduces are in flight together; returns once every gradient holds the sum.
  void all_reduce();

  std::size_t buckets() const { return plan_.size(); }
  // The gradient bytes each all_reduce() sends into the collectives (the payload; a ring
  // all-reduce puts about 2 (N - 1) / N times this on each rank's link).
  std::size_t bytes_per_step() const { return bytes_; }
  double last_seconds() const { return last_seconds_; }

 private:
  Communicator& comm_;
  std::vector<torch::Tensor> parameters_;
  std::vector<std::vector<std::size_t>> plan_;
  std::vector<torch::Tensor> flat_;  // one contiguous buffer per bucket
  std::size_t bytes_ = 0;
  double last_seconds_ = 0;
};

// Rank 0's values of `tensors` (parameters, buffers: any dtypes) on every rank, in place,
// in one broadcast per dtype.
void broadcast_from_rank0(Communicator& comm, const std::vector<torch::Tensor>& tensors);

}  // namespace geomloss::trainers
