#include "geomloss/trainers/data_parallel.h"

#include <chrono>
#include <map>
#include <stdexcept>

#include <torch/utils.h>

namespace geomloss::trainers {

std::vector<std::vector<std::size_t>> plan_buckets(const std::vector<std::size_t>& bytes, std::size_t cap_bytes) {
  if (cap_bytes == 0) throw std::invalid_argument("plan_buckets: the bucket cap must be positive");
  std::vector<std::vector<std::size_t>> plan;
  std::size_t filled = 0;
  for (std::size_t k = bytes.size(); k-- > 0;) {
    if (plan.empty() || (filled + bytes[k] > cap_bytes && !plan.back().empty())) {
      plan.emplace_back();
      filled = 0;
    }
    plan.back().push_back(k);
    filled += bytes[k];
  }
  return plan;
}

namespace {

// The contiguous elements of `t` in its logical (row-major) order: the order every rank
// agrees on whatever memory layout (channels-last) its parameters have.
torch::Tensor logical_flat(const torch::Tensor& t) { return t.reshape({-1}); }

}  // namespace

GradientReducer::GradientReducer(Communicator& comm, std::vector<torch::Tensor> parameters, std::size_t cap_bytes)
    : comm_(comm), parameters_(std::move(parameters)) {
  std::vector<std::size_t> bytes;
  for (const auto& p : parameters_) {
    if (p.scalar_type() != parameters_.front().scalar_type() || p.device() != parameters_.front().device()) {
      throw std::invalid_argument("GradientReducer: every parameter must have the same dtype and device");
    }
    bytes.push_back(static_cast<std::size_t>(p.numel()) * p.element_size());
  }
  plan_ = plan_buckets(bytes, cap_bytes);
  for (const auto& bucket : plan_) {
    std::int64_t n = 0;
    for (std::size_t k : bucket) n += parameters_[k].numel();
    flat_.push_back(torch::empty({n}, parameters_.front().options()));
    bytes_ += static_cast<std::size_t>(n) * parameters_.front().element_size();
  }
}

void GradientReducer::all_reduce() {
  const auto start = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  for (std::size_t b = 0; b < plan_.size(); ++b) {
    std::int64_t at = 0;
    for (std::size_t k : plan_[b]) {
      const auto& p = parameters_[k];
      auto slice = flat_[b].narrow(0, at, p.numel());
      if (p.grad().defined()) {
        slice.copy_(logical_flat(p.grad()));
      } else {
        slice.zero_();
      }
      at += p.numel();
    }
  }
  comm_.all_reduce_sum(flat_);
  for (std::size_t b = 0; b < plan_.size(); ++b) {
    std::int64_t at = 0;
    for (std::size_t k : plan_[b]) {
      auto& p = parameters_[k];
      const auto summed = flat_[b].narrow(0, at, p.numel()).view(p.sizes());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(summed);
      } else {
        p.mutable_grad() = summed.clone();
      }
      at += p.numel();
    }
  }
  last_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void broadcast_from_rank0(Communicator& comm, const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  std::map<std::pair<int, std::string>, std::vector<torch::Tensor>> groups;  // by dtype and device
  for (const auto& t : tensors) {
    if (t.numel() > 0) groups[{static_cast<int>(t.scalar_type()), t.device().str()}].push_back(t);
  }
  std::vector<torch::Tensor> flats;
  for (const auto& [kind, members] : groups) {
    std::vector<torch::Tensor> parts;
    for (const auto& t : members) parts.push_back(logical_flat(t));
    flats.push_back(torch::cat(parts));
  }
  comm.broadcast(flats);
  std::size_t g = 0;
  for (auto& [kind, members] : groups) {
    std::int64_t at = 0;
    for (auto& t : members) {
      t.copy_(flats[g].narrow(0, at, t.numel()).view(t.sizes()));
      at += t.numel();
    }
    ++g;
  }
}

}  // namespace geomloss::trainers
