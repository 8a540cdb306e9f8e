// Data-parallel `geomloss train` as users run it: real processes over TCP on localhost.
//
//   - 2 ranks x batch 16 end with the parameters of 1 process x batch 32 after 20 steps (to
//     within 1e-4 relative, or twice what one process differs from itself at another thread
//     count), for the beta, sigma and reprojection losses (batch norm frozen: no batch statistics), on a
//     dataset whose images without any visible point all fall to rank 1, so the two ranks'
//     reprojection means have different denominators;
//   - under torchrun (standalone and static rendezvous) the ranks train exactly as under
//     `geomloss launch`;
//   - a rank killed mid-run makes the other exit within 60 s naming it, the last checkpoint is
//     exactly an uninterrupted run's, and the run resumes on one process; `geomloss launch`
//     stops every rank when one dies;
//   - a NaN on one rank stops both at the same step; ranks with different settings or data
//     refuse to start, naming the difference.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/types.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/testing/command.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/training.h"
#include "geomloss/util/launcher.h"
#include "trainer_test_support.h"

extern char** environ;

namespace geomloss::trainers {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr int kGlobalBatch = 32;
constexpr int kSteps = 20;
constexpr std::uint64_t kSeed = 7;
constexpr int kTrainImages = 160;

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<nlohmann::json> read_log(const fs::path& run) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run / "log.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

// A process started in the background, its stdout and stderr in a file.
struct Background {
  pid_t pid = -1;
  fs::path output;

  // Waits up to `limit_s`; the exit status, 128 + signal, or -1 when it is still running.
  int wait(double limit_s) {
    const auto until = Clock::now() + std::chrono::milliseconds(static_cast<long>(limit_s * 1000));
    while (Clock::now() < until) {
      int status = 0;
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
  ~Background() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

std::unique_ptr<Background> start(const std::vector<std::string>& argv, const fs::path& output) {
  auto b = std::make_unique<Background>();
  b->output = output;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const int rc = posix_spawn(&b->pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  return b;
}

// The words of a command line (no quoting needed: the paths are temp folders).
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Every parameter of a run's final network, and its s_x, s_q.
struct Network {
  std::map<std::string, torch::Tensor> tensors;
  double s_x = 0, s_q = 0;
  std::int64_t iteration = 0;
};

Network network_of(const fs::path& checkpoint) {
  PoseNet model(Backbone::kCompact);
  const CheckpointState st = load_checkpoint(checkpoint, *model, nullptr, false);
  Network n;
  for (const auto& p : model->named_parameters()) n.tensors[p.key()] = p.value().detach().clone();
  n.s_x = st.s_x;
  n.s_q = st.s_q;
  n.iteration = st.iteration;
  return n;
}

// How far two networks are apart: the L2 norm of the difference of all their parameters
// relative to the norm of the parameters, and the largest difference of one parameter.
struct Difference {
  double relative_l2 = 0, largest = 0;
};

Difference difference(const Network& a, const Network& b) {
  double diff2 = 0, norm2 = 0;
  Difference d;
  for (const auto& [name, t] : a.tensors) {
    const auto delta = (t - b.tensors.at(name)).to(torch::kFloat64);
    diff2 += delta.pow(2).sum().item<double>();
    norm2 += t.to(torch::kFloat64).pow(2).sum().item<double>();
    d.largest = std::max(d.largest, delta.abs().max().item<double>());
  }
  d.relative_l2 = std::sqrt(diff2 / norm2);
  return d;
}

class DataParallelTraining : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("data_parallel_training");
    const fs::path raw = dir_->path() / "raw";
    testing::write_small_street(raw, kTrainImages, 8, 96, 72);
    make_pointless_images_fall_to_rank_1(raw, data());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  // A copy of `raw` in which the training images that, in the first kSteps batches, sit only
  // in rank 1's half of the global batch see no point at all.
  static void make_pointless_images_fall_to_rank_1(const fs::path& raw, const fs::path& out) {
    datasets::Dataset d = datasets::read_dataset(raw);
    std::map<std::size_t, std::set<int>> ranks_of;  // train position -> ranks that get it
    for (std::int64_t it = 0; it < kSteps; ++it) {
      const auto indices = BatchLoader::training_indices(d.train.size(), kGlobalBatch, kSeed, it);
      for (int r = 0; r < 2; ++r) {
        const SlotRange s = batch_shard(kGlobalBatch, 2, r);
        for (int k = s.begin; k < s.end; ++k) ranks_of[indices[static_cast<std::size_t>(k)]].insert(r);
      }
    }
    std::set<sfm::image_t> pointless;
    for (const auto& [position, ranks] : ranks_of) {
      if (ranks == std::set<int>{1}) pointless.insert(d.train[position]);
    }
    pointless_ = pointless.size();
    for (sfm::image_t id : pointless) {
      for (auto& p : d.scene.images.at(id).points2D) p.point3D_id = sfm::kInvalidPoint3DId;
    }
    for (auto it = d.scene.points3D.begin(); it != d.scene.points3D.end();) {
      auto& track = it->second.track;
      track.erase(std::remove_if(track.begin(), track.end(),
                                 [&](const sfm::TrackElement& e) { return pointless.count(e.image_id) > 0; }),
                  track.end());
      it = track.empty() ? d.scene.points3D.erase(it) : std::next(it);
    }
    std::vector<std::string> train, test;
    for (auto id : d.train) train.push_back(d.scene.images.at(id).name);
    for (auto id : d.test) test.push_back(d.scene.images.at(id).name);
    datasets::DatasetMetadata m = d.metadata;
    m.images_dir = d.images_path().string();
    datasets::write_dataset(out, d.scene, train, test, m);
  }

  static fs::path data() { return dir_->path() / "data"; }
  static fs::path run(const std::string& name) { return dir_->path() / name; }

  // The options every run of a comparison shares.
  static std::string options(const std::string& loss, const fs::path& out, int iterations = kSteps) {
    return "--data " + data().string() + " --out " + out.string() + " --loss " + loss +
           " --backbone compact --batch " + std::to_string(kGlobalBatch) +
           " --resize 72 --crop 64 --lr 1e-3 --iterations " + std::to_string(iterations) +
           " --workers 1 --log-every 5 --checkpoint-every 10 --points-per-image 64 --freeze-batch-norm --quiet --seed " +
           std::to_string(kSeed);
  }
  static geomloss::testing::CommandResult geomloss(const std::string& args) {
    return geomloss::testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
  }
  static geomloss::testing::CommandResult one_process(const std::string& loss, const fs::path& out,
                                                      int iterations = kSteps, int threads = 1) {
    return geomloss("train " + options(loss, out, iterations) + " --threads " + std::to_string(threads));
  }
  static geomloss::testing::CommandResult two_ranks(const std::string& loss, const fs::path& out) {
    return geomloss("launch --nproc 2 --threads-per-proc 1 train " + options(loss, out));
  }

  void expect_two_ranks_train_as_one(const std::string& loss) {
    ASSERT_GE(pointless_, 3u) << "the dataset needs images without points that only rank 1 gets";
    const auto one = run(loss + "_1x32"), two = run(loss + "_2x16");
    const auto r1 = one_process(loss, one);
    ASSERT_EQ(r1.exit_code, 0) << r1.output;
    const auto r2 = two_ranks(loss, two);
    ASSERT_EQ(r2.exit_code, 0) << r2.output;
    EXPECT_THAT(r2.output, HasSubstr("data-parallel, 2 ranks (gloo"));

    const Network a = network_of(one / "checkpoints" / "final.pt");
    const Network b = network_of(two / "checkpoints" / "final.pt");
    EXPECT_EQ(b.iteration, kSteps);
    const Difference d = difference(a, b);
    // The noise floor: the same one-process run with two threads sums in another order, and
    // Adam, dividing by the root of tiny second moments, turns that into weight differences of
    // up to about lr on a few weights (1.9e-4 relative for sigma on the street of 21 December,
    // against 4e-6 for beta). Two ranks must be no further from one process than that.
    const auto other_threads = run(loss + "_1x32_threads2");
    const auto r3 = one_process(loss, other_threads, kSteps, 2);
    ASSERT_EQ(r3.exit_code, 0) << r3.output;
    const Difference floor = difference(a, network_of(other_threads / "checkpoints" / "final.pt"));
    std::cout << loss << ": relative L2 difference " << d.relative_l2 << ", largest " << d.largest
              << "; one process at 1 and 2 threads: " << floor.relative_l2 << ", largest " << floor.largest << "\n";
    EXPECT_LT(d.relative_l2, std::max(1e-4, 2 * floor.relative_l2)) << loss;
    EXPECT_NEAR(a.s_x, b.s_x, 1e-5);
    EXPECT_NEAR(a.s_q, b.s_q, 1e-5);

    const auto la = read_log(one), lb = read_log(two);
    ASSERT_EQ(la.size(), lb.size());
    for (std::size_t i = 0; i < la.size(); ++i) {
      for (const char* key : {"loss", "loss_x", "loss_q"}) {
        const double x = la[i][key].get<double>(), y = lb[i][key].get<double>();
        EXPECT_NEAR(x, y, 1e-4 * std::abs(x)) << loss << " line " << i << " " << key;
      }
      if (loss == "reprojection" || loss == "weighted-reprojection") {
        EXPECT_NEAR(la[i]["points_used"].get<double>(), lb[i]["points_used"].get<double>(), 1e-9);
      }
      if (loss == "weighted-reprojection") {  // s_g starts from the global first batch and learns alike
        EXPECT_NEAR(la[i]["s_g"].get<double>(), lb[i]["s_g"].get<double>(), 1e-5) << "line " << i;
      }
      EXPECT_FALSE(la[i].contains("world_size"));
      EXPECT_EQ(lb[i]["world_size"], 2);
      EXPECT_NEAR(lb[i]["images_per_s_per_rank"].get<double>(), lb[i]["images_per_s"].get<double>() / 2, 1e-9);
      EXPECT_GT(lb[i]["allreduce_ms"].get<double>(), 0.0);
      // Every gradient Adam steps, once per step: the network's (and s_x, s_q for sigma) in float32.
      std::size_t values = 0;
      for (const auto& [name, t] : a.tensors) values += static_cast<std::size_t>(t.numel());
      if (loss == "sigma") values += 2;
      if (loss == "weighted-reprojection") values += 3;  // s_x, s_q and s_g
      EXPECT_EQ(lb[i]["allreduce_bytes"].get<std::size_t>(), 4 * values);
    }
    const auto summary = nlohmann::json::parse(read_text(two / "summary.json"));
    EXPECT_EQ(summary["world_size"], 2);
    EXPECT_EQ(summary["settings"]["batch"], kGlobalBatch);
  }

  static TempDir* dir_;
  static std::size_t pointless_;
};
TempDir* DataParallelTraining::dir_ = nullptr;
std::size_t DataParallelTraining::pointless_ = 0;

TEST_F(DataParallelTraining, TwoRanksOfSixteenTrainAsOneProcessOfThirtyTwoWithBeta) {
  expect_two_ranks_train_as_one("beta");
}

TEST_F(DataParallelTraining, TwoRanksOfSixteenTrainAsOneProcessOfThirtyTwoWithSigma) {
  expect_two_ranks_train_as_one("sigma");
}

TEST_F(DataParallelTraining, TwoRanksOfSixteenTrainAsOneProcessOfThirtyTwoWithReprojection) {
  expect_two_ranks_train_as_one("reprojection");
}

TEST_F(DataParallelTraining, TwoRanksOfSixteenTrainAsOneProcessOfThirtyTwoWithWeightedReprojection) {
  expect_two_ranks_train_as_one("weighted-reprojection");
}

// Fine-tuned from a weighted-reprojection run (--init), the ranks start from rank 0's s_g, the
// one in that run's checkpoint, and keep it equal; a one-process fine-tune starts there too.
TEST_F(DataParallelTraining, RanksStartFromTheInitRunsLogVarianceOfTheReprojectionTerm) {
  const auto init = run("weighted_init"), one = run("weighted_ft_1x32"), two = run("weighted_ft_2x16");
  auto r = one_process("weighted-reprojection", init, 10);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double s_g = read_log(init).back()["s_g"].get<double>();
  r = geomloss("train " + options("weighted-reprojection", one, 10) + " --init " + init.string() + " --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = geomloss("launch --nproc 2 --threads-per-proc 1 train " + options("weighted-reprojection", two, 10) + " --init " +
               init.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto la = read_log(one), lb = read_log(two);
  ASSERT_EQ(la.size(), lb.size());
  ASSERT_FALSE(la.empty());
  // Adam moves s_g by about --lr (1e-3) a step: 5 steps into the fine-tune it is still near the init's.
  EXPECT_NEAR(la.front()["s_g"].get<double>(), s_g, 0.02);
  for (std::size_t i = 0; i < la.size(); ++i) {
    EXPECT_NEAR(la[i]["s_g"].get<double>(), lb[i]["s_g"].get<double>(), 1e-5) << "line " << i;
  }
}

// torchrun starts the ranks as `geomloss launch` does (its standalone rendezvous: rank 0 hosts
// the store; its static one: the agent does, keys under /worker/attempt_0), and they train
// bit for bit alike.
TEST_F(DataParallelTraining, UnderTorchrunTheRanksTrainAsUnderLaunch) {
  if (!fs::exists("/usr/bin/torchrun")) GTEST_SKIP() << "no /usr/bin/torchrun (python3-torch)";
  const auto launched = run("beta_launch");
  const auto r = two_ranks("beta", launched);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Network reference = network_of(launched / "checkpoints" / "final.pt");
  // Debian's torchrun (torch 1.13 on Python 3.11) cannot parse its default --redirects 0 / --tee 0
  // (Std.from_str returns None for 0): teeing stderr (2) works.
  const std::string torchrun = "/usr/bin/torchrun --redirects 2 --tee 2 --log_dir " + (dir_->path() / "torchrun_logs").string();
  const std::string ranks = " --nproc_per_node 2 --no_python " + std::string(GEOMLOSS_TORCH_BINARY) + " train ";
  const int port = util::free_tcp_port();
  for (const auto& [name, rendezvous] :
       std::vector<std::pair<std::string, std::string>>{{"standalone", " --standalone"},
                                                        {"static", " --nnodes 1 --node_rank 0 --master_addr 127.0.0.1 "
                                                                   "--master_port " + std::to_string(port)}}) {
    const auto out = run("beta_torchrun_" + name);
    const auto t = geomloss::testing::run_command("OMP_NUM_THREADS=1 " + torchrun + rendezvous + ranks +
                                                  options("beta", out));
    ASSERT_EQ(t.exit_code, 0) << name << "\n" << t.output;
    EXPECT_THAT(t.output, HasSubstr("data-parallel, 2 ranks")) << name;
    const Network n = network_of(out / "checkpoints" / "final.pt");
    EXPECT_EQ(difference(reference, n).largest, 0.0) << name;
  }
}

TEST_F(DataParallelTraining, AKilledRankIsNamedWithinAMinuteAndTheRunResumesOnOneProcess) {
  const auto out = run("fault");
  const int port = util::free_tcp_port();
  std::vector<std::unique_ptr<Background>> ranks;
  for (int r = 0; r < 2; ++r) {
    ranks.push_back(start(words(std::string(GEOMLOSS_TORCH_BINARY) + " train " + options("beta", out, 400) +
                                " --threads 1 --dist-url tcp://127.0.0.1:" + std::to_string(port) +
                                " --world-size 2 --rank " + std::to_string(r)),
                          dir_->path() / ("fault_rank" + std::to_string(r) + ".txt")));
  }
  // Mid-run: a checkpoint written and more steps logged after it.
  const auto until = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < until && !(fs::exists(out / "checkpoints" / "latest.pt") && read_log(out).size() >= 5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(out / "checkpoints" / "latest.pt")) << read_text(ranks[0]->output);
  ASSERT_EQ(ranks[0]->wait(0), -1) << "rank 0 ended before the kill:\n" << read_text(ranks[0]->output);
  ::kill(ranks[1]->pid, SIGKILL);
  const auto killed = Clock::now();
  EXPECT_EQ(ranks[1]->wait(10), 128 + SIGKILL);
  const int status = ranks[0]->wait(90);
  const double took = std::chrono::duration<double>(Clock::now() - killed).count();
  const std::string said = read_text(ranks[0]->output);
  EXPECT_NE(status, 0) << said;
  EXPECT_NE(status, -1) << "rank 0 still runs 90 s after rank 1 was killed";
  EXPECT_LT(took, 60.0);
  EXPECT_THAT(said, HasSubstr("rank 1 of 2 is lost"));
  EXPECT_THAT(said, HasSubstr("--resume"));

  // The last checkpoint is whole: it holds what an uninterrupted 2-rank run holds at its
  // iteration, bit for bit. The run resumes on one process, exactly as that run does.
  const Network at_kill = network_of(out / "checkpoints" / "latest.pt");
  ASSERT_GE(at_kill.iteration, 10);
  ASSERT_LE(at_kill.iteration, 40);
  const auto reference = run("fault_reference");
  const auto r = geomloss("launch --nproc 2 --threads-per-proc 1 train " +
                          options("beta", reference, static_cast<int>(at_kill.iteration)));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(difference(at_kill, network_of(reference / "checkpoints" / "latest.pt")).largest, 0.0);
  for (const auto& dir : {out, reference}) {
    const auto resumed = geomloss("train " + options("beta", dir, 50) + " --resume --threads 1");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_THAT(resumed.output, HasSubstr("finished after 50 iterations"));
  }
  EXPECT_EQ(difference(network_of(out / "checkpoints" / "final.pt"), network_of(reference / "checkpoints" / "final.pt"))
                .largest,
            0.0);
  EXPECT_EQ(read_log(out).size(), 10u);  // one line per 5 iterations, the killed run's tail dropped
  EXPECT_FALSE(read_log(out).back().contains("world_size"));  // the last lines came from one process
}

// The pids of a process's children (Linux: /proc/PID/task/PID/children).
std::vector<pid_t> children_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  std::vector<pid_t> out;
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

// The RANK a process was started with, -1 when unknown.
int rank_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  for (std::string var; std::getline(in, var, '\0');) {
    if (var.rfind("RANK=", 0) == 0) return std::stoi(var.substr(5));
  }
  return -1;
}

TEST_F(DataParallelTraining, LaunchStopsEveryRankWhenOneDies) {
  const auto out = run("launch_fault");
  auto launch = start(words(std::string(GEOMLOSS_BINARY) + " launch --nproc 2 --threads-per-proc 1 --grace 5 train " +
                            options("beta", out, 400)),
                      dir_->path() / "launch_fault.txt");
  const auto until = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < until && read_log(out).size() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::vector<pid_t> ranks = children_of(launch->pid);
  ASSERT_EQ(ranks.size(), 2u) << read_text(launch->output);
  pid_t victim = -1, survivor = -1;
  for (pid_t p : ranks) (rank_of(p) == 1 ? victim : survivor) = p;
  ASSERT_GT(victim, 0);
  ASSERT_GT(survivor, 0);
  ::kill(victim, SIGKILL);
  const auto killed = Clock::now();
  const int status = launch->wait(60);
  const double took = std::chrono::duration<double>(Clock::now() - killed).count();
  const std::string said = read_text(launch->output);
  EXPECT_EQ(status, 1) << said;
  EXPECT_LT(took, 30.0);
  EXPECT_THAT(said, HasSubstr("rank 1 of 2 (pid " + std::to_string(victim) + ") was killed by signal 9"));
  EXPECT_THAT(said, HasSubstr("geomloss: error: rank 1 of 2 was killed by signal 9"));
  EXPECT_EQ(::kill(survivor, 0), -1);  // rank 0 is gone too (reaped by launch)
  EXPECT_EQ(errno, ESRCH);
}

// Rank 0 runs here (its loss poisoned at step 7, as a numerical blow-up on one rank would),
// rank 1 as `geomloss train --dist-url`: both stop at step 7.
TEST_F(DataParallelTraining, ANanOnOneRankStopsEveryRankAtTheSameStep) {
  const auto out = run("nan");
  const int port = util::free_tcp_port();
  auto rank1 = start(words(std::string(GEOMLOSS_TORCH_BINARY) + " train " + options("beta", out) +
                           " --threads 1 --dist-url tcp://127.0.0.1:" + std::to_string(port) + " --world-size 2 --rank 1"),
                     dir_->path() / "nan_rank1.txt");
  TrainSettings s;
  s.data = data();
  s.out = out;
  s.loss = LossKind::kBeta;
  s.backbone = "compact";
  s.batch = kGlobalBatch;
  s.resize = 72;
  s.crop = 64;
  s.lr = 1e-3;
  s.iterations = kSteps;
  s.workers = 1;
  s.threads = 1;
  s.log_every = 5;
  s.checkpoint_every = 10;
  s.points_per_image = 64;
  s.freeze_batch_norm = true;
  s.seed = kSeed;
  TrainHooks hooks;
  hooks.poison_iteration = 7;
  const TrainResult r = train(s, false, hooks, distributed_from_url("tcp://127.0.0.1:" + std::to_string(port), 0, 2));
  EXPECT_EQ(r.status, RunStatus::kDiverged);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_THAT(r.stages[0].message, HasSubstr("at iteration 7 on rank 0"));
  EXPECT_EQ(rank1->wait(60), 1);
  EXPECT_THAT(read_text(rank1->output), HasSubstr("training diverged"));
  const auto log = read_log(out);
  ASSERT_EQ(log.size(), 1u);  // the line of iteration 5; none after the NaN
  EXPECT_EQ(log[0]["iteration"], 5);
  EXPECT_FALSE(fs::exists(out / "checkpoints" / "final.pt"));
}

TEST_F(DataParallelTraining, RanksWithOtherSettingsOrDataRefuseToStart) {
  const auto other_data = dir_->path() / "other_data";
  testing::write_small_street(other_data, 40, 4, 96, 72, /*seed=*/5);
  const int port = util::free_tcp_port();
  const auto out = run("mismatch");
  std::string rank1 = std::string(GEOMLOSS_TORCH_BINARY) + " train " + options("beta", out) +
                      " --threads 1 --dist-url tcp://127.0.0.1:" + std::to_string(port) + " --world-size 2 --rank 1";
  rank1.replace(rank1.find("--seed 7"), 8, "--seed 8");
  rank1.replace(rank1.find(data().string()), data().string().size(), other_data.string());
  auto one = start(words(rank1), dir_->path() / "mismatch_rank1.txt");
  auto zero = start(words(std::string(GEOMLOSS_TORCH_BINARY) + " train " + options("beta", out) +
                          " --threads 1 --dist-url tcp://127.0.0.1:" + std::to_string(port) + " --world-size 2 --rank 0"),
                    dir_->path() / "mismatch_rank0.txt");
  for (auto* rank : {zero.get(), one.get()}) {
    EXPECT_EQ(rank->wait(60), 1);
    const std::string said = read_text(rank->output);
    EXPECT_THAT(said, HasSubstr("the ranks of this data-parallel run disagree"));
    EXPECT_THAT(said, HasSubstr("rank 1 has seed = 8, rank 0 7"));
    EXPECT_THAT(said, HasSubstr("rank 1 has dataset_fingerprint = "));
  }
  EXPECT_FALSE(fs::exists(out / "log.jsonl"));
}

}  // namespace
}  // namespace geomloss::trainers
