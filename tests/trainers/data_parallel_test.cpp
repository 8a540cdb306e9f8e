// The pieces of data-parallel training that need no training run: where a rank finds the
// others (torchrun's variables, --dist-url), how a global batch is split, the gradient
// buckets, and the Communicator itself with two ranks as two threads of this process over a
// real TCPStore and Gloo process group: sums, broadcasts, gathers, and a peer that fails or
// vanishes being named.
#include <chrono>
#include <future>
#include <map>
#include <numeric>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/data_parallel.h"
#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/samples.h"
#include "geomloss/util/launcher.h"
#include "trainer_test_support.h"

namespace geomloss::trainers {
namespace {

using ::testing::HasSubstr;

// An environment for distributed_from_environment.
std::function<const char*(const char*)> env_of(const std::map<std::string, std::string>& vars) {
  return [vars](const char* name) -> const char* {
    const auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DistributedOptions, TorchrunsEnvironment) {
  EXPECT_FALSE(distributed_from_environment(env_of({})).has_value());
  const auto o = distributed_from_environment(env_of({{"RANK", "3"},
                                                      {"WORLD_SIZE", "4"},
                                                      {"LOCAL_RANK", "1"},
                                                      {"LOCAL_WORLD_SIZE", "2"},
                                                      {"MASTER_ADDR", "node0"},
                                                      {"MASTER_PORT", "29500"},
                                                      {"TORCHELASTIC_USE_AGENT_STORE", "False"}}));
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->rank, 3);
  EXPECT_EQ(o->world_size, 4);
  EXPECT_EQ(o->local_rank, 1);
  EXPECT_EQ(o->local_world_size, 2);
  EXPECT_EQ(o->host, "node0");
  EXPECT_EQ(o->port, 29500);
  EXPECT_FALSE(o->agent_store);
  EXPECT_TRUE(o->distributed());
  // torchrun's static rendezvous: its agent hosts the store, workers' keys under the attempt.
  const auto agent = distributed_from_environment(env_of({{"RANK", "0"},
                                                          {"WORLD_SIZE", "2"},
                                                          {"MASTER_ADDR", "h"},
                                                          {"MASTER_PORT", "1234"},
                                                          {"TORCHELASTIC_USE_AGENT_STORE", "True"},
                                                          {"TORCHELASTIC_RESTART_COUNT", "2"}}));
  ASSERT_TRUE(agent.has_value());
  EXPECT_TRUE(agent->agent_store);
  EXPECT_EQ(agent->store_prefix, "/worker/attempt_2");
}

TEST(DistributedOptions, ABadEnvironmentNamesTheVariable) {
  EXPECT_THAT(error_of([] { distributed_from_environment(env_of({{"WORLD_SIZE", "2"}})); }), HasSubstr("RANK"));
  EXPECT_THAT(error_of([] {
                distributed_from_environment(
                    env_of({{"WORLD_SIZE", "2"}, {"RANK", "2"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "1"}}));
              }),
              HasSubstr("RANK is '2', expected an integer in [0, 1]"));
  EXPECT_THAT(error_of([] { distributed_from_environment(env_of({{"WORLD_SIZE", "2"}, {"RANK", "0"}})); }),
              HasSubstr("MASTER_ADDR"));
  EXPECT_THAT(error_of([] {
                distributed_from_environment(
                    env_of({{"WORLD_SIZE", "2"}, {"RANK", "0"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "http"}}));
              }),
              HasSubstr("MASTER_PORT is 'http'"));
  EXPECT_THAT(error_of([] { distributed_from_environment(env_of({{"WORLD_SIZE", "two"}})); }),
              HasSubstr("WORLD_SIZE is 'two'"));
}

TEST(DistributedOptions, DistUrl) {
  const DistributedOptions o = distributed_from_url("tcp://10.0.0.5:29501", 1, 3);
  EXPECT_EQ(o.host, "10.0.0.5");
  EXPECT_EQ(o.port, 29501);
  EXPECT_EQ(o.rank, 1);
  EXPECT_EQ(o.world_size, 3);
  const DistributedOptions v6 = distributed_from_url("tcp://[::1]:7000", 0, 2);
  EXPECT_EQ(v6.host, "::1");
  EXPECT_EQ(v6.port, 7000);
  EXPECT_THAT(error_of([] { distributed_from_url("env://", 0, 2); }), HasSubstr("expected tcp://HOST:PORT"));
  EXPECT_THAT(error_of([] { distributed_from_url("tcp://host", 0, 2); }), HasSubstr("the port is missing"));
  EXPECT_THAT(error_of([] { distributed_from_url("tcp://host:99999", 0, 2); }), HasSubstr("port"));
  EXPECT_THAT(error_of([] { distributed_from_url("tcp://host:1", 2, 2); }), HasSubstr("rank 2 is outside [0, 2)"));
}

TEST(BatchShard, ContiguousNearlyEqualShardsCoverTheBatch) {
  for (int batch : {1, 7, 16, 33}) {
    for (int shards = 1; shards <= std::min(batch, 5); ++shards) {
      int next = 0, smallest = batch, largest = 0;
      for (int s = 0; s < shards; ++s) {
        const SlotRange r = batch_shard(batch, shards, s);
        EXPECT_EQ(r.begin, next) << batch << " " << shards << " " << s;
        next = r.end;
        smallest = std::min(smallest, r.size());
        largest = std::max(largest, r.size());
      }
      EXPECT_EQ(next, batch);
      EXPECT_LE(largest - smallest, 1);
      EXPECT_GE(smallest, 1);
    }
  }
  EXPECT_EQ(batch_shard(10, 3, 0).size(), 4);  // the first batch % shards shards hold one more
  EXPECT_EQ(batch_shard(10, 3, 2).size(), 3);
  EXPECT_THROW(batch_shard(2, 3, 0), std::invalid_argument);
  EXPECT_THROW(batch_shard(8, 2, 2), std::invalid_argument);
}

TEST(PlanBuckets, FromTheLastParameterUnderTheCap) {
  // Bytes of parameters 0..5; cap 100.
  const auto plan = plan_buckets({40, 30, 150, 20, 50, 60}, 100);
  const std::vector<std::vector<std::size_t>> expected = {{5}, {4, 3}, {2}, {1, 0}};
  EXPECT_EQ(plan, expected);
  std::set<std::size_t> seen;
  for (const auto& b : plan) seen.insert(b.begin(), b.end());
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_EQ(plan_buckets({1, 2, 3}, 1000), (std::vector<std::vector<std::size_t>>{{2, 1, 0}}));
  EXPECT_THROW(plan_buckets({1}, 0), std::invalid_argument);
}

// Two loaders holding shards 0 and 1 of a global batch of 8 give, together, exactly the images,
// labels and crops of one loader holding the whole batch.
TEST(BatchShard, ShardsOfALoaderAreTheWholeBatchsSlots) {
  testing::TempDir tmp("data_parallel_shards");
  testing::write_small_street(tmp.path() / "data", 20, 2, 64, 48);
  const auto dataset = datasets::read_dataset(tmp.path() / "data");
  SampleOptions so;
  so.with_points = true;
  so.max_points_per_image = 16;
  const auto samples = make_samples(dataset, "train", so);
  LoaderOptions lo;
  lo.batch = 8;
  lo.resize = 40;
  lo.crop = 32;
  lo.seed = 5;
  lo.workers = 1;
  BatchLoader whole(samples, lo);
  lo.shards = 2;
  lo.shard = 0;
  BatchLoader first(samples, lo);
  lo.shard = 1;
  BatchLoader second(samples, lo);
  for (std::int64_t it : {0, 1, 2, 7}) {
    const Batch w = whole.get(it), a = first.get(it), b = second.get(it);
    ASSERT_EQ(a.indices.size(), 4u);
    ASSERT_EQ(b.indices.size(), 4u);
    std::vector<std::size_t> joined = a.indices;
    joined.insert(joined.end(), b.indices.begin(), b.indices.end());
    EXPECT_EQ(joined, w.indices) << it;
    EXPECT_TRUE(torch::equal(torch::cat({a.images, b.images}), w.images)) << it;  // the same crops
    EXPECT_TRUE(torch::equal(torch::cat({a.x, b.x}), w.x));
    EXPECT_TRUE(torch::equal(torch::cat({a.intrinsics, b.intrinsics}), w.intrinsics));
    EXPECT_TRUE(torch::equal(torch::cat({a.points, b.points}), w.points));
  }
  lo.shards = 9;
  lo.shard = 0;
  EXPECT_THROW(BatchLoader(samples, lo), std::invalid_argument);  // more ranks than slots
}

// Ranks as threads of this process: each joins with its own Communicator.
class TwoRanks : public ::testing::Test {
 protected:
  DistributedOptions options(int rank) const {
    DistributedOptions o;
    o.world_size = 2;
    o.rank = rank;
    o.local_world_size = 2;
    o.local_rank = rank;
    o.host = "127.0.0.1";
    o.port = port_;
    o.timeout_s = 60;
    o.heartbeat_timeout_s = 3;
    return o;
  }
  // Runs body(rank, communicator) on two threads and returns what each returned.
  template <typename F>
  auto on_both(F body) {
    using R = decltype(body(0, std::declval<Communicator&>()));
    auto run = [this, body](int rank) {
      std::unique_ptr<Communicator> c = Communicator::join(options(rank));
      R r = body(rank, *c);
      return r;
    };
    auto zero = std::async(std::launch::async, run, 0);
    auto one = std::async(std::launch::async, run, 1);
    return std::make_pair(zero.get(), one.get());
  }
  int port_ = util::free_tcp_port();
};

TEST_F(TwoRanks, SumsBroadcastsAndGathers) {
  const auto [r0, r1] = on_both([](int rank, Communicator& c) {
    EXPECT_EQ(c.rank(), rank);
    EXPECT_EQ(c.world_size(), 2);
    std::vector<torch::Tensor> t{torch::full({3}, rank + 1.0, torch::kFloat64), torch::arange(4, torch::kInt64) * (rank + 1)};
    c.all_reduce_sum(t);
    std::vector<torch::Tensor> b{torch::full({2}, 10.0 * (rank + 1))};
    c.broadcast(b);
    const std::string bytes = c.broadcast_bytes(rank == 0 ? std::string("from rank 0\0!", 13) : "ignored");
    const auto texts = c.all_gather_text(rank == 0 ? "zero" : "the first rank");
    c.finish();
    return std::make_tuple(t[0], t[1], b[0], bytes, texts);
  });
  for (const auto& r : {r0, r1}) {
    EXPECT_TRUE(torch::equal(std::get<0>(r), torch::full({3}, 3.0, torch::kFloat64)));
    EXPECT_TRUE(torch::equal(std::get<1>(r), torch::arange(4, torch::kInt64) * 3));
    EXPECT_TRUE(torch::equal(std::get<2>(r), torch::full({2}, 10.0)));
    EXPECT_EQ(std::get<3>(r), std::string("from rank 0\0!", 13));
    EXPECT_EQ(std::get<4>(r), (std::vector<std::string>{"zero", "the first rank"}));
  }
}

// The reducer sums each gradient whatever the parameter's memory layout and fills in a missing
// one; broadcast_from_rank0 gives every rank rank 0's tensors of every dtype.
TEST_F(TwoRanks, GradientsAreSummedAndRankZerosStateIsCopied) {
  // Each rank's parameter values, drawn here (the global generator is not for two threads).
  std::vector<std::vector<torch::Tensor>> initial;
  for (int rank = 0; rank < 2; ++rank) {
    torch::manual_seed(100 + rank);
    initial.push_back({torch::randn({4, 3, 1, 1}).contiguous(torch::MemoryFormat::ChannelsLast), torch::randn({5}),
                       torch::randn({2, 3, 3, 2}).contiguous(torch::MemoryFormat::ChannelsLast), torch::randn({})});
  }
  auto make = [&](int rank) {
    std::vector<torch::Tensor> p;
    for (const auto& t : initial[static_cast<std::size_t>(rank)]) p.push_back(t.clone().requires_grad_(true));
    // Gradients from a loss, except parameter 1 on rank 1 (a parameter this rank did not use).
    auto loss = (p[0] * p[0]).sum() + 3 * p[2].sum() + (rank + 2) * p[3];
    if (rank == 0) loss = loss + (p[1] * p[1]).sum();
    loss.backward();
    return p;
  };
  std::vector<torch::Tensor> expected;
  {
    const auto a = make(0), b = make(1);
    for (std::size_t k = 0; k < 4; ++k) {
      const auto ga = a[k].grad().defined() ? a[k].grad() : torch::zeros_like(a[k]);
      const auto gb = b[k].grad().defined() ? b[k].grad() : torch::zeros_like(b[k]);
      expected.push_back((ga + gb).contiguous());
    }
    ASSERT_FALSE(b[1].grad().defined());
  }
  const auto [g0, g1] = on_both([&](int rank, Communicator& c) {
    auto p = make(rank);
    GradientReducer reducer(c, p, /*cap_bytes=*/64);  // several buckets
    EXPECT_GT(reducer.buckets(), 1u);
    EXPECT_EQ(reducer.bytes_per_step(), (12u + 5u + 36u + 1u) * 4u);
    reducer.all_reduce();
    std::vector<torch::Tensor> grads;
    for (auto& t : p) grads.push_back(t.grad().contiguous());
    // Rank 0's buffers of two dtypes.
    std::vector<torch::Tensor> state = {torch::full({3}, rank + 0.5), torch::full({2}, rank + 7, torch::kInt64)};
    broadcast_from_rank0(c, state);
    EXPECT_TRUE(torch::equal(state[0], torch::full({3}, 0.5)));
    EXPECT_TRUE(torch::equal(state[1], torch::full({2}, 7, torch::kInt64)));
    c.finish();
    return grads;
  });
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(torch::allclose(g0[k], expected[k])) << k;
    EXPECT_TRUE(torch::equal(g0[k], g1[k])) << k;  // the same sum on both ranks
  }
}

TEST_F(TwoRanks, AnAnnouncedFailureIsNamedByThePeer) {
  const auto [e0, e1] = on_both([](int rank, Communicator& c) -> std::string {
    if (rank == 1) {
      c.announce_failure("could not read image 17");
      return "";
    }
    try {
      torch::Tensor t = torch::ones({2});
      c.all_reduce_sum(t);  // rank 1 never joins it
    } catch (const DistributedError& e) {
      EXPECT_EQ(e.lost_rank(), 1);
      return e.what();
    }
    return "(no error)";
  });
  EXPECT_THAT(e0, HasSubstr("rank 1 of 2 failed: could not read image 17"));
}

TEST_F(TwoRanks, ARankThatVanishesIsNamedWithinTheHeartbeatTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const auto [e0, e1] = on_both([](int rank, Communicator& c) -> std::string {
    if (rank == 1) return "";  // leaves without finish(): its connections close, its beats stop
    try {
      torch::Tensor t = torch::ones({2});
      c.all_reduce_sum(t);
    } catch (const DistributedError& e) {
      EXPECT_EQ(e.lost_rank(), 1);
      return e.what();
    }
    return "(no error)";
  });
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_THAT(e0, HasSubstr("rank 1 of 2 is lost: no heartbeat for 3 s"));
  EXPECT_LT(took, 30.0);
}

TEST(Communicator, ARankAloneTimesOutAtTheRendezvousNamingTheAddress) {
  DistributedOptions o;
  o.world_size = 2;
  o.rank = 0;
  o.host = "127.0.0.1";
  o.port = util::free_tcp_port();
  o.timeout_s = 1;
  EXPECT_THAT(error_of([&] { Communicator::join(o); }),
              HasSubstr("rendezvous of rank 0 of 2 at 127.0.0.1:" + std::to_string(o.port) + " failed"));
  EXPECT_EQ(backend_unavailable("gloo"), "");
  EXPECT_THAT(backend_unavailable("mpi"), HasSubstr("unknown backend 'mpi'"));
}

}  // namespace
}  // namespace geomloss::trainers
