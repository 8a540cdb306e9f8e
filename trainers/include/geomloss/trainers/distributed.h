// Data-parallel training over PyTorch's own distributed engine, c10d (docs/training.md,
// "Data-parallel training"): a TCPStore for the rendezvous, ProcessGroupGloo on CPUs
// (ProcessGroupNCCL where LibTorch has CUDA) for the collectives, and a heartbeat over the
// store so that a rank that dies is named by the others within seconds instead of Gloo's
// 30-minute default timeout. The c10d headers stay in one file (src/distributed.cpp); this
// header needs LibTorch's tensors only.
//
// Ranks are started the way torchrun starts them (RANK, WORLD_SIZE, LOCAL_RANK,
// LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT; `geomloss launch` sets them for local ranks) or
// with an explicit tcp://HOST:PORT, rank and world size. Rank 0 hosts the store unless
// torchrun's agent does (TORCHELASTIC_USE_AGENT_STORE=True, its static rendezvous), as in
// torch.distributed's env:// rendezvous.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/types.h>

#include "geomloss/trainers/distributed_options.h"

namespace geomloss::trainers {

// Whether this build can train data-parallel with `backend` (gloo needs libgloo-dev at build
// time, nccl a CUDA LibTorch with NCCL); "" when it can, else why not.
std::string backend_unavailable(const std::string& backend);

// A collective that could not finish: a peer died, hung, or failed. what() names the rank
// when the heartbeat identified it (lost_rank() >= 0).
class DistributedError : public std::runtime_error {
 public:
  DistributedError(const std::string& message, int lost_rank)
      : std::runtime_error(message), lost_rank_(lost_rank) {}
  int lost_rank() const { return lost_rank_; }

 private:
  int lost_rank_;
};

// This process's membership of the group. Every collective blocks until it finishes on every
// rank, and throws DistributedError as soon as the heartbeat finds a rank dead, hung
// (no beat for heartbeat_timeout_s) or failed (announce_failure), naming it. All ranks must
// call the collectives in the same order with tensors of the same shapes.
class Communicator {
 public:
  // Rendezvous, then the process group and the heartbeat. std::runtime_error naming the
  // store's address when not every rank joins within timeout_s.
  static std::unique_ptr<Communicator> join(const DistributedOptions& options);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  int rank() const;
  int world_size() const;
  const DistributedOptions& options() const;

  // Elementwise sums over the ranks, in place. The tensors are reduced concurrently (one
  // collective each, all started before the first is waited for).
  void all_reduce_sum(std::vector<torch::Tensor>& tensors);
  void all_reduce_sum(torch::Tensor& tensor);
  // Rank 0's values of each tensor, in place, on every rank.
  void broadcast(std::vector<torch::Tensor>& tensors);
  // Rank 0's bytes (any length) on every rank; other ranks' argument is ignored.
  std::string broadcast_bytes(const std::string& bytes);
  // Every rank's text, in rank order, on every rank.
  std::vector<std::string> all_gather_text(const std::string& text);

  // Tells the other ranks that this one is stopping because of `message`, so they stop with
  // it named instead of waiting for the heartbeat. Never throws.
  void announce_failure(const std::string& message) noexcept;
  // A clean end: waits until every rank got here, then stops the heartbeat. After it, no
  // collective may be called.
  void finish();

  struct Impl;

 private:
  explicit Communicator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace geomloss::trainers
