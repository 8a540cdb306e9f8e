// Where a data-parallel rank finds the others (distributed.h): torchrun's environment or
// --dist-url. Free of LibTorch, so training.h and the command line can name it cheaply.
#pragma once

#include <cstdlib>
#include <functional>
#include <optional>
#include <string>

namespace geomloss::trainers {

struct DistributedOptions {
  int world_size = 1;        // 1: one process, no process group
  int rank = 0;
  int local_rank = 0;        // on this machine (picks cuda:LOCAL_RANK with --device cuda)
  int local_world_size = 1;  // ranks on this machine (shares the cores between them)
  std::string host;          // of the rendezvous store
  int port = 0;
  std::string backend = "gloo";  // "gloo" (CPU) or "nccl" (CUDA builds of LibTorch)
  // Rendezvous (all ranks joined) and any single collective must finish within this.
  double timeout_s = 300;
  // A rank whose heartbeat has not moved for this long is lost; beats go every second.
  double heartbeat_timeout_s = 15;
  // torchrun's agent hosts the store (every rank is a client, keys under store_prefix).
  bool agent_store = false;
  std::string store_prefix;

  bool distributed() const { return world_size > 1; }
};

// The options torchrun's environment gives, read through `env` (std::getenv by default);
// std::nullopt when WORLD_SIZE is not set. std::invalid_argument naming the variable when one
// is missing or not a number in range.
std::optional<DistributedOptions> distributed_from_environment(
    const std::function<const char*(const char*)>& env = [](const char* name) { return std::getenv(name); });

// The options of --dist-url tcp://HOST:PORT --rank R --world-size N. std::invalid_argument
// for another scheme, a missing port, or a rank outside [0, N).
DistributedOptions distributed_from_url(const std::string& url, int rank, int world_size);

}  // namespace geomloss::trainers
