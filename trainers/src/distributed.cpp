// The one file that includes c10d (trainers/include/geomloss/trainers/distributed.h). Gloo's
// headers come with ProcessGroupGloo.hpp and need USE_C10D_GLOO, which CMake sets for this
// file alone when libgloo-dev is installed.
#include "geomloss/trainers/distributed.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <thread>

#if defined(GEOMLOSS_WITH_GLOO)
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif
#if defined(GEOMLOSS_WITH_NCCL)
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

namespace geomloss::trainers {

namespace {

int parse_int(const std::string& text, const std::string& what, long min, long max) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || value < min || value > max) {
    throw std::invalid_argument(what + " is '" + text + "', expected an integer in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

void check_rank(int rank, int world_size, const std::string& what) {
  if (world_size < 1) throw std::invalid_argument(what + ": the world size must be at least 1");
  if (rank < 0 || rank >= world_size) {
    throw std::invalid_argument(what + ": rank " + std::to_string(rank) + " is outside [0, " +
                                std::to_string(world_size) + ")");
  }
}

}  // namespace

std::optional<DistributedOptions> distributed_from_environment(const std::function<const char*(const char*)>& env) {
  const char* world = env("WORLD_SIZE");
  if (world == nullptr) return std::nullopt;
  auto variable = [&](const char* name, bool required, const char* fallback) -> std::string {
    const char* v = env(name);
    if (v != nullptr) return v;
    if (required) {
      throw std::invalid_argument(std::string("WORLD_SIZE is set but ") + name +
                                  " is not (torchrun sets RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR and MASTER_PORT)");
    }
    return fallback;
  };
  DistributedOptions o;
  o.world_size = parse_int(world, "environment variable WORLD_SIZE", 1, 1 << 20);
  o.rank = parse_int(variable("RANK", true, ""), "environment variable RANK", 0, o.world_size - 1);
  o.local_world_size =
      parse_int(variable("LOCAL_WORLD_SIZE", false, "1"), "environment variable LOCAL_WORLD_SIZE", 1, o.world_size);
  o.local_rank =
      parse_int(variable("LOCAL_RANK", false, "0"), "environment variable LOCAL_RANK", 0, o.local_world_size - 1);
  if (o.world_size > 1) {
    o.host = variable("MASTER_ADDR", true, "");
    if (o.host.empty()) throw std::invalid_argument("environment variable MASTER_ADDR is empty");
    o.port = parse_int(variable("MASTER_PORT", true, ""), "environment variable MASTER_PORT", 1, 65535);
  }
  const char* agent = env("TORCHELASTIC_USE_AGENT_STORE");
  if (agent != nullptr && std::string(agent) == "True") {
    o.agent_store = true;
    o.store_prefix = "/worker/attempt_" + variable("TORCHELASTIC_RESTART_COUNT", false, "0");
  }
  return o;
}

DistributedOptions distributed_from_url(const std::string& url, int rank, int world_size) {
  const std::string scheme = "tcp://";
  if (url.rfind(scheme, 0) != 0) {
    throw std::invalid_argument("--dist-url '" + url + "': expected tcp://HOST:PORT");
  }
  std::string rest = url.substr(scheme.size());
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  std::string host, port;
  if (!rest.empty() && rest.front() == '[') {  // [IPv6]:PORT
    const auto close = rest.find(']');
    if (close == std::string::npos || close + 1 >= rest.size() || rest[close + 1] != ':') {
      throw std::invalid_argument("--dist-url '" + url + "': expected tcp://[ADDRESS]:PORT");
    }
    host = rest.substr(1, close - 1);
    port = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument("--dist-url '" + url + "': the port is missing");
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  }
  if (host.empty()) throw std::invalid_argument("--dist-url '" + url + "': the host is missing");
  DistributedOptions o;
  check_rank(rank, world_size, "--rank / --world-size");
  o.world_size = world_size;
  o.rank = rank;
  o.host = host;
  o.port = parse_int(port, "the port of --dist-url", 1, 65535);
  return o;
}

std::string backend_unavailable(const std::string& backend) {
  if (backend == "gloo") {
#if defined(GEOMLOSS_WITH_GLOO)
    return "";
#else
    return "this geomloss was built without Gloo (install libgloo-dev, scripts/install-deps.sh, and reconfigure)";
#endif
  }
  if (backend == "nccl") {
#if defined(GEOMLOSS_WITH_NCCL)
    return "";
#else
    return "this LibTorch has no CUDA and NCCL (Debian's libtorch-dev is CPU-only): use --dist-backend gloo";
#endif
  }
  return "unknown backend '" + backend + "' (expected gloo or nccl)";
}

#if defined(GEOMLOSS_WITH_GLOO)

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

milliseconds to_ms(double seconds) { return milliseconds(static_cast<std::int64_t>(seconds * 1000)); }

std::string key(const char* kind, int rank) { return std::string("geomloss/") + kind + "/" + std::to_string(rank); }

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

// How many ranks have read a failure announcement.
const std::string kFailureSeen = "geomloss/failure_seen";

// What the heartbeat found, shared with the completion callbacks of collectives (which may
// outlive the Communicator when a collective is abandoned after a failure).
struct Verdict {
  std::mutex mutex;
  std::condition_variable changed;
  std::string message;  // non-empty once a peer is lost or failed
  int rank = -1;        // that peer, when known
};

}  // namespace

struct Communicator::Impl {
  DistributedOptions options;
  c10::intrusive_ptr<c10d::Store> store;       // rendezvous, settings, failures
  c10::intrusive_ptr<c10d::Store> beat_store;  // the heartbeat's own connection
  c10::intrusive_ptr<c10d::ProcessGroup> group;
  torch::Device device = torch::kCPU;          // where the backend reduces (cuda for NCCL)
  std::shared_ptr<Verdict> verdict = std::make_shared<Verdict>();
  std::thread heartbeat;
  std::mutex stop_mutex;
  std::condition_variable stop_cv;
  bool stopping = false;
  bool abandoned = false;  // a collective failed: the group's threads may be stuck in it
  bool finished = false;

  std::string store_address() const { return options.host + ":" + std::to_string(options.port); }

  c10::intrusive_ptr<c10d::Store> connect(bool server, bool wait_workers, double timeout_s) const {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(options.port);
    so.isServer = server;
    so.numWorkers = static_cast<std::size_t>(options.world_size);
    so.waitWorkers = wait_workers;
    so.timeout = to_ms(timeout_s);
    c10::intrusive_ptr<c10d::Store> s = c10::make_intrusive<c10d::TCPStore>(options.host, so);
    if (options.agent_store) s = c10::make_intrusive<c10d::PrefixStore>(options.store_prefix, s);
    return s;
  }

  void judge(int rank, const std::string& message) {
    std::lock_guard<std::mutex> lock(verdict->mutex);
    if (!verdict->message.empty()) return;
    verdict->message = message;
    verdict->rank = rank;
    verdict->changed.notify_all();
  }

  // Every second: beat, then look at the others' beats, failures and clean ends.
  void beat_loop() {
    const int n = options.world_size, me = options.rank;
    std::vector<std::int64_t> last(n, -1);
    std::vector<Clock::time_point> moved(n, Clock::now());
    std::vector<bool> done(n, false);
    for (;;) {
      try {
        beat_store->add(key("beat", me), 1);
        for (int k = 0; k < n; ++k) {
          if (k == me || done[k]) continue;
          if (beat_store->check({key("failed", k)})) {
            const auto why = beat_store->get(key("failed", k));
            judge(k, "rank " + std::to_string(k) + " of " + std::to_string(n) + " failed: " +
                         std::string(why.begin(), why.end()));
            beat_store->add(kFailureSeen, 1);  // the failed rank may host the store: it waits for this
            done[k] = true;
            continue;
          }
          if (beat_store->check({key("done", k)})) {
            done[k] = true;
            continue;
          }
          const std::int64_t beats = beat_store->add(key("beat", k), 0);
          const auto now = Clock::now();
          if (beats != last[k]) {
            last[k] = beats;
            moved[k] = now;
          } else if (std::chrono::duration<double>(now - moved[k]).count() > options.heartbeat_timeout_s) {
            std::ostringstream m;
            m << "rank " << k << " of " << n << " is lost: no heartbeat for " << options.heartbeat_timeout_s
              << " s (its process died, was killed or hangs)";
            judge(k, m.str());
          }
        }
      } catch (const std::exception& e) {
        std::string first_line = e.what();
        first_line = first_line.substr(0, first_line.find('\n'));
        if (!options.agent_store) {
          judge(0, "rank 0 of " + std::to_string(n) + " is lost: the rendezvous store it hosts at " +
                       store_address() + " stopped answering (" + first_line + ")");
        } else {
          judge(-1, "the rendezvous store at " + store_address() + " stopped answering (" + first_line + ")");
        }
        return;
      }
      std::unique_lock<std::mutex> lock(stop_mutex);
      if (stop_cv.wait_for(lock, std::chrono::seconds(1), [&] { return stopping; })) return;
    }
  }

  void stop_heartbeat() {
    {
      std::lock_guard<std::mutex> lock(stop_mutex);
      stopping = true;
    }
    stop_cv.notify_all();
    if (heartbeat.joinable()) heartbeat.join();
  }

  [[noreturn]] void fail(const std::string& what, const std::string& detail) {
    abandoned = true;
    std::lock_guard<std::mutex> lock(verdict->mutex);
    throw DistributedError(verdict->message.empty() ? what + " failed: " + detail
                                                    : verdict->message + " (during " + what + ")",
                           verdict->rank);
  }

  // Waits for a collective, watching the heartbeat's verdict. A collective that fails (Gloo
  // sees a closed connection at once when a peer dies) waits for the heartbeat to say which
  // rank it was, so the error names it.
  void wait(const c10::intrusive_ptr<c10d::Work>& work, const std::string& what) {
    auto future = work->getFuture();
    std::shared_ptr<Verdict> v = verdict;
    future->addCallback([v](c10::ivalue::Future&) {
      std::lock_guard<std::mutex> lock(v->mutex);
      v->changed.notify_all();
    });
    const auto deadline = Clock::now() + to_ms(options.timeout_s + 10);
    {
      std::unique_lock<std::mutex> lock(v->mutex);
      while (!future->completed()) {
        if (!v->message.empty()) {
          lock.unlock();
          fail(what, "");
        }
        if (Clock::now() > deadline) {
          lock.unlock();
          fail(what, "it did not finish within " + std::to_string(options.timeout_s) + " s (--dist-timeout)");
        }
        v->changed.wait_for(lock, std::chrono::milliseconds(500));
      }
    }
    if (future->hasError()) {
      std::string detail;
      try {
        std::rethrow_exception(future->exception_ptr());
      } catch (const c10::Error& e) {
        detail = e.what_without_backtrace();
      } catch (const std::exception& e) {
        detail = e.what();
      }
      std::unique_lock<std::mutex> lock(v->mutex);
      v->changed.wait_for(lock, to_ms(options.heartbeat_timeout_s + 3), [&] { return !v->message.empty(); });
      lock.unlock();
      fail(what, detail + "; no rank was identified as lost");
    }
  }

  // A tensor the backend can reduce in place: dense, contiguous, on its device.
  torch::Tensor staged(const torch::Tensor& t) const {
    if (t.device() == device && t.is_contiguous()) return t;
    return t.to(device).contiguous();
  }

  // One collective per tensor (start(group, {staged tensor})), all started before the first is
  // waited for; a staged copy goes back into its tensor. what(i) names collective i in errors.
  template <typename Start, typename What>
  void each(std::vector<torch::Tensor>& tensors, const Start& start, const What& what) {
    std::vector<torch::Tensor> staged_tensors;
    std::vector<c10::intrusive_ptr<c10d::Work>> works;
    for (const auto& t : tensors) {
      std::vector<at::Tensor> one{staged(t)};
      staged_tensors.push_back(one[0]);
      works.push_back(start(*group, one));
    }
    for (std::size_t i = 0; i < works.size(); ++i) {
      wait(works[i], what(staged_tensors[i]));
      if (!staged_tensors[i].is_same(tensors[i])) tensors[i].copy_(staged_tensors[i]);
    }
  }
};

std::unique_ptr<Communicator> Communicator::join(const DistributedOptions& options) {
  check_rank(options.rank, options.world_size, "Communicator::join");
  const std::string why = backend_unavailable(options.backend);
  if (!why.empty()) throw std::runtime_error("--dist-backend " + options.backend + ": " + why);
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  const bool server = !options.agent_store && options.rank == 0;
  try {
    impl->store = impl->connect(server, true, options.timeout_s);
    impl->beat_store = impl->connect(false, false, options.timeout_s);
    const auto pg_store = c10::make_intrusive<c10d::PrefixStore>("geomloss_pg/", impl->store);
    if (options.backend == "nccl") {
#if defined(GEOMLOSS_WITH_NCCL)
      impl->device = torch::Device(torch::kCUDA, options.local_rank);
      auto o = c10d::ProcessGroupNCCL::Options::create();
      o->timeout = to_ms(options.timeout_s);
      impl->group = c10::make_intrusive<c10d::ProcessGroupNCCL>(pg_store, options.rank, options.world_size, o);
#endif
    } else {
      auto o = c10d::ProcessGroupGloo::Options::create(to_ms(options.timeout_s));
      // As torch.distributed: GLOO_SOCKET_IFNAME picks the interfaces, else the address this
      // machine's hostname resolves to (or the loopback).
      if (const char* names = std::getenv("GLOO_SOCKET_IFNAME"); names != nullptr && *names != '\0') {
        std::stringstream list(names);
        for (std::string name; std::getline(list, name, ',');) {
          o->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(name));
        }
      } else {
        o->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
      }
      impl->group = c10::make_intrusive<c10d::ProcessGroupGloo>(pg_store, options.rank, options.world_size, o);
    }
  } catch (const std::exception& e) {
    const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
    throw std::runtime_error("rendezvous of rank " + std::to_string(options.rank) + " of " +
                             std::to_string(options.world_size) + " at " + impl->store_address() + " failed: " +
                             (c10_error ? c10_error->what_without_backtrace() : e.what()) +
                             " (are all ranks started, with the same MASTER_ADDR:" +
                             "MASTER_PORT or --dist-url, within --dist-timeout " +
                             std::to_string(static_cast<int>(options.timeout_s)) + " s?)");
  }
  Impl* raw = impl.get();
  impl->heartbeat = std::thread([raw] { raw->beat_loop(); });
  return std::unique_ptr<Communicator>(new Communicator(std::move(impl)));
}

Communicator::Communicator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Communicator::~Communicator() {
  impl_->stop_heartbeat();
  // A group with a collective stuck on a dead peer would block its destructor until Gloo's
  // timeout: leave it to the process's exit instead.
  if (impl_->abandoned) impl_->group.release();
}

int Communicator::rank() const { return impl_->options.rank; }
int Communicator::world_size() const { return impl_->options.world_size; }
const DistributedOptions& Communicator::options() const { return impl_->options; }

void Communicator::all_reduce_sum(std::vector<torch::Tensor>& tensors) {
  impl_->each(
      tensors, [](c10d::ProcessGroup& g, std::vector<at::Tensor>& one) { return g.allreduce(one); },
      [](const torch::Tensor& t) { return "an all-reduce of " + std::to_string(t.numel()) + " values"; });
}

void Communicator::all_reduce_sum(torch::Tensor& tensor) {
  std::vector<torch::Tensor> one{tensor};
  all_reduce_sum(one);
}

void Communicator::broadcast(std::vector<torch::Tensor>& tensors) {
  impl_->each(
      tensors, [](c10d::ProcessGroup& g, std::vector<at::Tensor>& one) { return g.broadcast(one); },
      [](const torch::Tensor&) { return std::string("a broadcast from rank 0"); });
}

std::string Communicator::broadcast_bytes(const std::string& bytes) {
  std::vector<torch::Tensor> size{torch::tensor({static_cast<std::int64_t>(bytes.size())}, torch::kInt64)};
  broadcast(size);
  const std::int64_t n = size[0].item<std::int64_t>();
  std::vector<torch::Tensor> data{torch::zeros({std::max<std::int64_t>(n, 1)}, torch::kUInt8)};
  if (rank() == 0 && n > 0) std::memcpy(data[0].data_ptr<std::uint8_t>(), bytes.data(), bytes.size());
  broadcast(data);
  return std::string(reinterpret_cast<const char*>(data[0].data_ptr<std::uint8_t>()), static_cast<std::size_t>(n));
}

std::vector<std::string> Communicator::all_gather_text(const std::string& text) {
  const int n = world_size();
  // Lengths by a sum (each rank fills its own slot), then the padded texts the same way: two
  // collectives of the kind every backend has.
  torch::Tensor lengths = torch::zeros({n}, torch::kInt64);
  lengths[rank()] = static_cast<std::int64_t>(text.size());
  all_reduce_sum(lengths);
  const std::int64_t longest = std::max<std::int64_t>(1, lengths.max().item<std::int64_t>());
  torch::Tensor texts = torch::zeros({n, longest}, torch::kInt32);
  {
    auto a = texts.accessor<std::int32_t, 2>();
    for (std::size_t i = 0; i < text.size(); ++i) a[rank()][static_cast<std::int64_t>(i)] = static_cast<unsigned char>(text[i]);
  }
  all_reduce_sum(texts);
  std::vector<std::string> out;
  auto a = texts.accessor<std::int32_t, 2>();
  auto length = lengths.accessor<std::int64_t, 1>();
  for (int k = 0; k < n; ++k) {
    std::string s;
    for (std::int64_t i = 0; i < length[k]; ++i) s.push_back(static_cast<char>(a[k][i]));
    out.push_back(std::move(s));
  }
  return out;
}

void Communicator::announce_failure(const std::string& message) noexcept {
  try {
    impl_->beat_store->set(key("failed", rank()), bytes_of(message));
    // The store lives in this process (rank 0 outside torchrun's agent) and goes when it
    // exits: give the others' heartbeats (one look a second) time to read the message.
    if (!impl_->options.agent_store && rank() == 0) {
      const auto until = Clock::now() + std::chrono::seconds(5);
      while (Clock::now() < until && impl_->beat_store->add(kFailureSeen, 0) < world_size() - 1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  } catch (...) {
    // The store is gone too: the heartbeat tells the others.
  }
}

void Communicator::finish() {
  if (impl_->finished) return;
  impl_->beat_store->set(key("done", rank()), bytes_of("1"));
  impl_->wait(impl_->group->barrier(), "the final barrier");
  impl_->finished = true;
  impl_->stop_heartbeat();
}

#else  // no Gloo: every entry point says why

struct Communicator::Impl {
  DistributedOptions options;
};

std::unique_ptr<Communicator> Communicator::join(const DistributedOptions& options) {
  throw std::runtime_error("--dist-backend " + options.backend + ": " + backend_unavailable(options.backend));
}
Communicator::Communicator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Communicator::~Communicator() = default;
int Communicator::rank() const { return impl_->options.rank; }
int Communicator::world_size() const { return impl_->options.world_size; }
const DistributedOptions& Communicator::options() const { return impl_->options; }
void Communicator::all_reduce_sum(std::vector<torch::Tensor>&) {}
void Communicator::all_reduce_sum(torch::Tensor&) {}
void Communicator::broadcast(std::vector<torch::Tensor>&) {}
std::string Communicator::broadcast_bytes(const std::string& bytes) { return bytes; }
std::vector<std::string> Communicator::all_gather_text(const std::string& text) { return {text}; }
void Communicator::announce_failure(const std::string&) noexcept {}
void Communicator::finish() {}

#endif

}  // namespace geomloss::trainers
