// `geomloss train` as a user runs it: --help, a short run's files, the refusal to overwrite a
// run, --resume, and readable errors.
#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "trainer_test_support.h"
#include "geomloss/testing/command.h"
#include "geomloss/trainers/pretraining.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/testing/files.h"
#include "geomloss/datasets/kapture.h"
#include "../datasets/kapture_fixtures.h"

#include <opencv2/imgcodecs.hpp>

namespace geomloss::trainers {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const auto r = geomloss::testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
  return {r.exit_code, r.output};
}

TEST(TrainCli, HelpExplainsEveryOptionWithItsDefault) {
  const Result r = run("train --help");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* opt : {"--data", "--out", "--loss", "--beta", "--norm", "--init", "--two-step", "--backbone",
                          "--pretrained", "--batch", "--lr", "--iterations", "--epochs", "--resize", "--crop",
                          "--threads", "--device", "--seed", "--resume"}) {
    EXPECT_THAT(r.output, HasSubstr(opt));
  }
  EXPECT_THAT(r.output, HasSubstr("=500"));   // --beta default
  EXPECT_THAT(r.output, HasSubstr("=64"));    // --batch
  EXPECT_THAT(r.output, HasSubstr("=0.0001"));  // --lr
  EXPECT_THAT(r.output, HasSubstr("=256"));   // --resize
  EXPECT_THAT(r.output, HasSubstr("=224"));   // --crop
}

// The long option names `geomloss COMMAND --help` lists, in its order.
std::vector<std::string> help_option_names(const std::string& command) {
  const Result r = run(command + " --help");
  EXPECT_EQ(r.status, 0) << r.output;
  std::vector<std::string> listed;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("  --") != 0) continue;
    listed.push_back(line.substr(4, line.find_first_of(" ,", 4) - 4));
  }
  return listed;
}

// Experiment plans check their training options against train_options.h: it must name
// exactly the options --help lists, in its order.
TEST(TrainCli, TheOptionListOfPlansIsTheHelpsList) {
  EXPECT_EQ(help_option_names("train"), geomloss::trainers::train_option_names());
}

// The same for `geomloss pretrain`, whose list the plans check pretraining jobs against.
TEST(TrainCli, ThePretrainOptionListOfPlansIsTheHelpsList) {
  EXPECT_EQ(help_option_names("pretrain"), geomloss::trainers::pretrain_option_names());
}

// pretrain's options are train's table entries (help and checks) with pretrain's own defaults.
TEST(TrainCli, PretrainTakesTrainsOptionsWithItsOwnDefaults) {
  const Result help = run("pretrain --help");
  ASSERT_EQ(help.status, 0) << help.output;
  const trainers::PretrainSettings defaults;
  for (const std::string name : {"backbone", "batch", "lr", "resize", "crop", "seed", "threads", "workers"}) {
    const trainers::TrainOption* o = trainers::find_train_option(name);
    ASSERT_NE(o, nullptr) << name;
    EXPECT_THAT(help.output, HasSubstr(o->help.substr(0, 30))) << name;
  }
  for (const std::string& shown : std::vector<std::string>{"=" + defaults.backbone, "=" + std::to_string(defaults.batch), "=0.001",
                                   "=" + std::to_string(defaults.iterations), "=" + std::to_string(defaults.resize),
                                   "=" + std::to_string(defaults.crop)}) {
    EXPECT_THAT(help.output, HasSubstr(shown));
  }
  // The table's checks: a crop below its range and a backbone not in the list are refused.
  for (const char* bad : {" --crop 8", " --backbone vgg16", " --workers 0"}) {
    const Result r = run(std::string("pretrain --data nowhere --out w.pt") + bad);
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_THAT(r.output, Not(HasSubstr("nowhere"))) << bad << ": refused before reading the data";
  }
}

TEST(TrainCli, ATruncatedJpegStopsTrainingNamingTheFile) {
  // The small street with its renders as JPEG photos, one of them cut to a third of its bytes
  // (an interrupted copy): training must stop at it and name it, never train on grey rows.
  TempDir tmp("train_cli");
  testing::write_small_street(tmp.path() / "png", 16, 4, 64, 48);
  const datasets::Dataset png = datasets::read_dataset(tmp.path() / "png");
  sfm::Scene scene = png.scene;
  std::vector<std::string> train, test;
  for (auto& [id, image] : scene.images) {
    const cv::Mat bgr = cv::imread((png.images_path() / image.name).string(), cv::IMREAD_COLOR);
    image.name.replace(image.name.size() - 4, 4, ".jpg");
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", bgr, jpeg);
    geomloss::testing::write_file(tmp.path() / "photos" / image.name, std::string(jpeg.begin(), jpeg.end()));
  }
  for (sfm::image_t id : png.train) train.push_back(scene.images.at(id).name);
  for (sfm::image_t id : png.test) test.push_back(scene.images.at(id).name);
  datasets::DatasetMetadata m = png.metadata;
  m.images_dir = (tmp.path() / "photos").string();
  datasets::write_dataset(tmp.path() / "data", scene, train, test, m);
  const auto cut = tmp.path() / "photos" / train[5];
  const std::string bytes = geomloss::testing::read_file_bytes(cut);
  geomloss::testing::write_file(cut, bytes.substr(0, bytes.size() / 3));

  const Result r = run("train --data " + (tmp.path() / "data").string() + " --out " + (tmp.path() / "run").string() +
                       " --backbone compact --batch 4 --resize 40 --crop 32 --iterations 2 --device cpu --quiet");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(cut.string()));
  EXPECT_THAT(r.output, HasSubstr("truncated"));
}

TEST(TrainCli, AFineTuneWithoutBackboneTakesTheInitRunsBackbone) {
  // docs/reproducing.md fine-tunes with --init and no --backbone: the network is the init
  // run's (here resnet18, not the default compact), from its run directory or a checkpoint.
  TempDir tmp("train_cli");
  const auto data = tmp.path() / "data";
  testing::write_small_street(data, 16, 4, 64, 48);
  const std::string common = " --data " + data.string() + " --batch 4 --resize 40 --crop 32 --iterations 2 --quiet";
  Result r = run("train --out " + (tmp.path() / "sigma").string() + " --loss sigma --backbone resnet18" + common);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string& init : {(tmp.path() / "sigma").string(),
                                  (tmp.path() / "sigma" / "checkpoints" / "final.pt").string()}) {
    const auto out = tmp.path() / ("geom-" + std::to_string(init.size()));
    r = run("train --out " + out.string() + " --loss reprojection --init " + init + common);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("is a resnet18 network: training a resnet18"));
    std::ifstream settings(out / "settings.json");
    EXPECT_EQ(nlohmann::json::parse(settings)["backbone"], "resnet18");
  }
  // An explicit --backbone that disagrees is still refused.
  r = run("train --out " + (tmp.path() / "bad").string() + " --loss reprojection --backbone compact --init " +
          (tmp.path() / "sigma").string() + common);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("is a resnet18 network, not compact"));
}

// --threads 0 takes OMP_NUM_THREADS where it is set (the first of a list), as LibTorch's OpenMP
// default does, else every core; a value that is no count from 1 to 1024 is ignored with a
// warning; an explicit --threads wins over the variable. The result line says how many the run used.
TEST(TrainCli, ThreadsComeFromOmpNumThreadsUnlessGiven) {
  TempDir tmp("train_cli_threads");
  const auto data = tmp.path() / "data";
  testing::write_small_street(data, 8, 2, 48, 36);
  const std::string common = " train --data " + data.string() +
                             " --backbone compact --batch 4 --resize 40 --crop 32 --iterations 2 --loss beta --out ";
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto said = [](int n) { return ", " + std::to_string(n) + (n == 1 ? " thread)" : " threads)"); };
  struct Case {
    std::string env, extra;
    int threads;
    bool warns = false;
  };
  const std::vector<Case> cases = {{"env -u OMP_NUM_THREADS", "", cores},
                                   {"env OMP_NUM_THREADS=1", "", 1},
                                   {"env OMP_NUM_THREADS=3", "", 3},
                                   {"env OMP_NUM_THREADS=3,1", "", 3},
                                   {"env OMP_NUM_THREADS=1", " --threads 2", 2},
                                   {"env OMP_NUM_THREADS=nonsense", "", cores, true},
                                   {"env OMP_NUM_THREADS=100000", "", cores, true}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.env + c.extra);
    const auto out = tmp.path() / ("run" + std::to_string(i));
    const auto r = geomloss::testing::run_command(c.env + " " + GEOMLOSS_BINARY + common + out.string() + c.extra);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr(said(c.threads))) << r.output;
    EXPECT_EQ(r.output.find("is not a thread count from 1 to 1024; ignoring it") != std::string::npos, c.warns)
        << r.output;
  }
}

TEST(TrainCli, ShortRunResumeAndErrors) {
  TempDir tmp("train_cli");
  const auto data = tmp.path() / "data";
  testing::write_small_street(data, 16, 4, 64, 48);
  const auto out = tmp.path() / "run";
  const std::string common = "train --data " + data.string() + " --out " + out.string() +
                             " --backbone compact --batch 4 --resize 40 --crop 32 --lr 1e-3 --log-every 2";
  Result r = run(common + " --loss sigma --iterations 6 --checkpoint-every 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sigma: finished after 6 iterations"));
  EXPECT_THAT(r.output, HasSubstr("per epoch"));
  std::ifstream log(out / "log.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(log, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  for (const char* key : {"iteration", "loss", "loss_x", "loss_q", "s_x", "s_q", "lr", "images_per_s"}) {
    EXPECT_TRUE(lines.back().contains(key)) << key;
  }
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "settings.json"));

  r = run(common + " --loss sigma --iterations 6");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("already holds a run"));
  EXPECT_THAT(r.output, HasSubstr("--overwrite to replace it"));
  EXPECT_NE(run(common + " --loss sigma --iterations 6 --resume --overwrite").status, 0) << "they exclude each other";

  // A resume keeps the stored settings: another value is an error naming the option and both
  // values, before anything trains; the same value, or a new budget or thread count, is fine.
  r = run("train --data " + data.string() + " --out " + out.string() + " --resume --iterations 10 --batch 8 --s-lr 0.1");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--batch 8 (the run has 4)"));
  EXPECT_THAT(r.output, HasSubstr("--s-lr 0.1 (the run has 0.0)"));
  EXPECT_THAT(r.output, HasSubstr((out / "settings.json").string()));
  EXPECT_THAT(r.output, Not(HasSubstr("resuming")));
  r = run("train --data " + data.string() + " --out " + out.string() +
          " --resume --iterations 10 --batch 4 --loss sigma --threads 1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("resuming"));
  EXPECT_THAT(r.output, HasSubstr("after 10 iterations"));

  // --overwrite replaces the run: a new log of its own 4 iterations (2 lines), not the old 10's.
  r = run(common + " --loss sigma --iterations 4 --overwrite");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("after 4 iterations"));
  EXPECT_THAT(r.output, Not(HasSubstr("resuming")));
  {
    std::ifstream again(out / "log.jsonl");
    std::size_t n = 0;
    for (std::string line; std::getline(again, line);) ++n;
    EXPECT_EQ(n, 2u);
  }

  // eval refuses an evaluation folder that holds one, naming the file and --overwrite.
  const auto eval_out = tmp.path() / "eval";
  const std::string eval = "eval --data " + data.string() + " --run " + out.string() + " --out " + eval_out.string();
  ASSERT_EQ(run(eval).status, 0);
  r = run(eval);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("already holds an evaluation (" + (eval_out / "summary.json").string() + ")"));
  EXPECT_THAT(r.output, HasSubstr("pass --overwrite"));
  ASSERT_EQ(run(eval + " --overwrite").status, 0);

  // predict --split test names the test photos as the split does, so eval --predictions scores the
  // file exactly as eval --run; poses of the whole photo folder need --ignore-extra, which reports
  // the train photos it leaves out.
  const auto split_csv = tmp.path() / "test_poses.csv", folder_csv = tmp.path() / "all_poses.csv";
  r = run("predict --run " + out.string() + " --split test --out " + split_csv.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("predict: 4 photos of the test split of"));
  r = run("predict --run " + out.string() + " --images " + (data / "images").string() + " --out " + folder_csv.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(run("predict --run " + out.string() + " --split test --images " + (data / "images").string() +
                " --out " + split_csv.string())
                .status,
            0)
      << "--split and --images exclude each other";
  const auto scored = tmp.path() / "scored";
  r = run("eval --data " + data.string() + " --predictions " + split_csv.string() + " --method sigma --out " +
          scored.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto median_of = [](const std::filesystem::path& dir) {
    std::ifstream in(dir / "summary.json");
    return nlohmann::json::parse(in)["median_position_m"].get<double>();
  };
  EXPECT_NEAR(median_of(scored), median_of(eval_out), 1e-6);
  r = run("eval --data " + data.string() + " --predictions " + folder_csv.string() + " --method sigma --out " +
          (tmp.path() / "folder").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("is not in the test split"));
  EXPECT_THAT(r.output, HasSubstr("--ignore-extra"));
  r = run("eval --data " + data.string() + " --predictions " + folder_csv.string() + " --method sigma --ignore-extra --out " +
          (tmp.path() / "folder").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("16 lines of " + folder_csv.string() + " name images outside the test split"));
  EXPECT_NEAR(median_of(tmp.path() / "folder"), median_of(eval_out), 1e-6);

  r = run("train --data " + (tmp.path() / "nowhere").string() + " --out " + (tmp.path() / "r2").string() +
          " --iterations 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("nowhere"));

  r = run(common + "x --loss magic --iterations 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--loss"));
}

// A kapture round trip: a dataset written as mapping/ + query/ kaptures (its photos through
// records_data links), imported with `import --format kapture`, its query records posed by a
// run as a kapture trajectories.txt and as visloc submission lines: every pose equals the CSV
// `predict --split test` writes for the same photos, and the CSV scores on the imported dataset.
TEST(TrainCli, KaptureQueriesArePosedAsKaptureTrajectoriesAndVislocLines) {
  TempDir tmp("train_cli_kapture");
  const auto data = tmp.path() / "data";
  testing::write_small_street(data, 16, 4, 64, 48);
  const auto out = tmp.path() / "run";
  Result r = run("train --data " + data.string() + " --out " + out.string() +
                 " --backbone compact --batch 4 --resize 40 --crop 32 --iterations 2 --loss sigma --quiet");
  ASSERT_EQ(r.status, 0) << r.output;

  const datasets::Dataset d = datasets::read_dataset(data);
  std::set<std::string> test;
  for (auto id : d.test) test.insert(d.scene.images.at(id).name);
  const auto k = tmp.path() / "kapture";
  geomloss::testing::KaptureFixtureOptions o;
  geomloss::testing::write_kapture(d.scene, k / "mapping", o, [&](const sfm::Image& im) { return !test.count(im.name); },
                                   d.images_path());
  o.reconstruction = false;
  geomloss::testing::write_kapture(d.scene, k / "query", o, [&](const sfm::Image& im) { return test.count(im.name) != 0; },
                                   d.images_path());
  const auto imported = tmp.path() / "imported";
  r = run("import --format kapture --input " + k.string() + " --out " + imported.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("mapping/ train, query/ test"));

  const auto csv = tmp.path() / "test.csv", traj = tmp.path() / "trajectories.txt", visloc = tmp.path() / "visloc.txt";
  ASSERT_EQ(run("predict --run " + out.string() + " --split test --out " + csv.string() + " --quiet").status, 0);
  r = run("predict --run " + out.string() + " --kapture " + (k / "query").string() + " --format kapture --out " +
          traj.string() + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 photos of the camera records of"));
  ASSERT_EQ(run("predict --run " + out.string() + " --kapture " + (k / "query").string() + " --format visloc --out " +
                visloc.string() + " --quiet")
                .status,
            0);
  // The CSV's poses, world to camera.
  std::map<std::string, sfm::Image> want;
  {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string field; std::getline(ss, field, ',');) f.push_back(field);
      sfm::Image im;
      im.q = {std::stod(f[4]), std::stod(f[5]), std::stod(f[6]), std::stod(f[7])};
      im.set_centre(Eigen::Vector3d(std::stod(f[1]), std::stod(f[2]), std::stod(f[3])));
      want[f[0]] = im;
    }
  }
  ASSERT_EQ(want.size(), 4u);
  std::ifstream records_in(k / "query" / "sensors" / "records_camera.txt");
  const auto records = datasets::read_kapture_records(records_in, "records_camera.txt");
  std::ifstream traj_in(traj);
  const auto poses = datasets::read_kapture_trajectories(traj_in, traj.string());
  ASSERT_EQ(poses.size(), records.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].timestamp, records[i].timestamp);
    EXPECT_EQ(poses[i].device_id, records[i].sensor_id);
    const sfm::Image& w = want.at(records[i].path);
    const Eigen::Vector4d q(w.q[0], w.q[1], w.q[2], w.q[3]);
    EXPECT_LT(std::min((poses[i].world_to_device.q - q.normalized()).norm(), (poses[i].world_to_device.q + q.normalized()).norm()), 1e-12);
    EXPECT_LT((poses[i].world_to_device.t - w.t).norm(), 1e-9) << records[i].path;
  }
  std::ifstream visloc_in(visloc);
  std::size_t lines = 0;
  for (std::string name; visloc_in >> name; ++lines) {
    double v[7];
    for (double& x : v) visloc_in >> x;
    ASSERT_TRUE(want.count(name)) << name;
    const Eigen::Vector4d q(v[0], v[1], v[2], v[3]);
    const sfm::Image& w = want.at(name);
    const Eigen::Vector4d wq = Eigen::Vector4d(w.q[0], w.q[1], w.q[2], w.q[3]).normalized();
    EXPECT_NEAR(q.norm(), 1, 1e-15);
    EXPECT_LT(std::min((q - wq).norm(), (q + wq).norm()), 1e-12) << name;
    EXPECT_LT((Eigen::Vector3d(v[4], v[5], v[6]) - want.at(name).t).norm(), 1e-9) << name;
  }
  EXPECT_EQ(lines, 4u);
  // --visloc-names basename: the file names alone (Aachen's submissions).
  ASSERT_EQ(run("predict --run " + out.string() + " --kapture " + (k / "query").string() +
                " --format visloc --visloc-names basename --out " + visloc.string() + " --quiet")
                .status,
            0);
  std::ifstream base_in(visloc);
  for (std::string line; std::getline(base_in, line);) {
    const std::string name = line.substr(0, line.find(' '));
    EXPECT_EQ(name.find('/'), std::string::npos) << line;
    EXPECT_TRUE(std::any_of(want.begin(), want.end(), [&](const auto& kv) {
      return std::filesystem::path(kv.first).filename() == name;
    })) << line;
  }

  // The predictions score on the imported dataset as on the original.
  r = run("eval --data " + imported.string() + " --predictions " + csv.string() + " --method sigma --out " +
          (tmp.path() / "scored").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("predict --run " + out.string() + " --split test --format kapture --out " + traj.string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--format kapture writes each record's timestamp and camera"));
}

// The data-parallel options refuse what cannot work before anything starts, saying why.
TEST(TrainCli, DataParallelOptionsAreCheckedUpFront) {
  const std::string base = "train --data nowhere --out nowhere --iterations 1";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {" --rank 1 --world-size 2", "--rank and --world-size go with --dist-url"},
      {" --dist-url tcp://127.0.0.1:1 --rank 0", "--dist-url needs --rank and --world-size"},
      {" --dist-url udp://host:1 --rank 0 --world-size 2", "expected tcp://HOST:PORT"},
      {" --dist-url tcp://127.0.0.1:1 --rank 2 --world-size 2", "rank 2 is outside [0, 2)"},
      // Debian's LibTorch has no CUDA, hence no NCCL.
      {" --dist-url tcp://127.0.0.1:1 --rank 0 --world-size 2 --dist-backend nccl",
       "--dist-backend nccl: this LibTorch has no CUDA and NCCL"},
  };
  for (const auto& [options, why] : refused) {
    const Result r = run(base + options);
    EXPECT_NE(r.status, 0) << options;
    EXPECT_THAT(r.output, HasSubstr(why)) << options;
  }
  // torchrun's variables, malformed.
  const auto env = geomloss::testing::run_command("WORLD_SIZE=2 RANK=x " + std::string(GEOMLOSS_BINARY) + " " + base);
  EXPECT_NE(env.exit_code, 0);
  EXPECT_THAT(env.output, HasSubstr("environment variable RANK is 'x'"));
}

TEST(TrainCli, LaunchRunsOnlyTrainAndListsItsOptions) {
  Result r = run("--help");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("launch"));
  r = run("launch --help");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* opt : {"--nproc", "--threads-per-proc", "--master-port", "--grace"}) {
    EXPECT_THAT(r.output, HasSubstr(opt));
  }
  r = run("launch --nproc 2 eval --run x");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("launch starts the ranks of `train`"));
  r = run("launch --nproc 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("launch starts the ranks of `train`"));
}

// Two ranks that fail the same way (a dataset that is not there) both exit with the reason,
// and `geomloss launch` reports the first as the failure.
TEST(TrainCli, LaunchReportsARankThatFails) {
  TempDir tmp("launch_cli");
  const Result r = run("launch --nproc 2 --threads-per-proc 1 train --data " + (tmp.path() / "nowhere").string() +
                       " --out " + (tmp.path() / "run").string() + " --iterations 2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("launch: 2 ranks of `train` on this machine, 1 thread each"));
  EXPECT_THAT(r.output, HasSubstr("nowhere"));
  EXPECT_THAT(r.output, HasSubstr("exited with status 1"));
  EXPECT_THAT(r.output, HasSubstr("--resume to continue"));
}

}  // namespace
}  // namespace geomloss::trainers
