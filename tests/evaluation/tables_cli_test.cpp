// `geomloss tables` run as the built binary on evaluation directories written here with
// write_eval_dir (a fixture dataset from datasets::write_dataset, a training log), checking the
// files it writes, their content, and its errors.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "geomloss/datasets/image_header.h"
#include "geomloss/testing/evaluations.h"
#include "geomloss/testing/command.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::make_info;
using testing::read_file_bytes;
using testing::prediction_for;
using testing::TempDir;

using geomloss::testing::CommandResult;

CommandResult run(const std::string& args) {
  return geomloss::testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
}

class TablesCliTest : public ::testing::Test {
 protected:
  TablesCliTest() : tmp_("tablescli"), dataset_(testing::make_fixture_dataset(tmp_.path() / "data")) {
    // A training run directory with a log for the sigma run.
    const fs::path run_dir = tmp_.path() / "runs" / "sigma";
    fs::create_directories(run_dir);
    std::ofstream log(run_dir / "log.jsonl");
    for (int i = 0; i <= 10; ++i) {
      log << nlohmann::json({{"iteration", 100 * i}, {"loss", 3.0 - 0.2 * i}, {"loss_x", 2.0 - 0.1 * i},
                             {"loss_q", 0.5 - 0.02 * i}, {"s_x", -0.1 * i}, {"s_q", -0.3 * i}})
                 .dump()
          << "\n";
    }
    const nlohmann::json with_data = {{"dataset_dir", (tmp_.path() / "data").string()}};
    // Errors (m, deg) per image frame_7, frame_8, frame_1.
    write("beta500", "beta", "beta = 500", {{0.5, 1}, {1, 2}, {2, 3}},
          {{"beta", 500}, {"dataset_dir", (tmp_.path() / "data").string()}});
    write("beta250", "beta", "beta = 250", {{1, 4}, {3, 6}, {4, 8}}, {{"beta", 250}});
    write("sigma", "sigma", "learned sigma", {{0.25, 1}, {0.5, 1.5}, {0.75, 2}},
          {{"run_dir", run_dir.string()}});
    write("reproj", "reprojection", "reprojection from scratch", {{9, 90}, {9, 90}, {9, 90}}, {},
          false);
  }

  void write(const std::string& name, const std::string& method, const std::string& label,
             const std::vector<std::pair<double, double>>& errors, nlohmann::json settings,
             bool converged = true) {
    const char* images[] = {"frame_7.png", "frame_8.png", "frame_1.png"};
    std::vector<Prediction> results;
    for (std::size_t i = 0; i < errors.size(); ++i) {
      results.push_back(prediction_for(dataset_, images[i], errors[i].first, errors[i].second));
    }
    if (settings.is_null()) settings = nlohmann::json::object();
    write_eval_dir(tmp_.path() / "evals" / name, dataset_, results,
                   make_info(method, label, "Fixture Street", converged, settings), 100);
  }

  std::string evals(const std::vector<std::string>& names) const {
    std::string s;
    for (const auto& n : names) s += " '" + (tmp_.path() / "evals" / n).string() + "'";
    return s;
  }
  fs::path out() const { return tmp_.path() / "report"; }

  TempDir tmp_;
  datasets::Dataset dataset_;
};

TEST_F(TablesCliTest, WritesTablesPlotsAndIndex) {
  const CommandResult r = run("tables --out '" + out().string() + "' --width 400 --height 300" +
                              evals({"beta500", "sigma", "beta250", "reproj"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tables: wrote"), std::string::npos) << r.output;

  // The loss-functions table: betas ascending, then sigma, then reprojection (not converged).
  EXPECT_EQ(read_file_bytes(out() / "loss_functions_fixture-street.csv"),
            "loss,median_position_m,median_rotation_deg,accuracy_2m_5deg,paper_median_position_m,"
            "paper_median_rotation_deg,paper_accuracy_2m_5deg\n"
            "beta = 250,3,6,0.333333333,--,--,--\n"  // frame_7 (1 m, 4 deg) is within
            "beta = 500,1,2,0.666666667,--,--,--\n"  // frame_1 lies on the 2 m limit: out (strict)
            "learned sigma,0.5,1.5,1,--,--,--\n"
            "reprojection from scratch,does not converge,does not converge,does not converge,--,--,"
            "--\n");
  const std::string md = read_file_bytes(out() / "loss_functions_fixture-street.md");
  EXPECT_NE(md.find("| β = 500 | 1.00 | 2.00 | 66.7% | -- | -- | -- |"), std::string::npos) << md;
  EXPECT_NE(read_file_bytes(out() / "loss_functions_fixture-street.tex").find("\\multicolumn{3}{c}{does not converge}"),
            std::string::npos);
  // The scenes table picks the best converged beta run (500) and names it.
  const std::string scenes = read_file_bytes(out() / "scenes.md");
  EXPECT_NE(scenes.find("| Fixture Street | -- | 1.00 m, 2.00° | -- | 0.50 m, 1.50° | -- | does not converge | -- |"),
            std::string::npos)
      << scenes;
  // The paper's other Table 3 columns follow ours.
  EXPECT_NE(scenes.find("| reported in the paper: Active Search (SIFT) | reported in the paper: Bayesian PoseNet |"),
            std::string::npos)
      << scenes;
  // The dataset of the evaluations that name it, beside the paper's Table 1.
  const std::string datasets_md = read_file_bytes(out() / "datasets.md");
  EXPECT_NE(datasets_md.find("| data | " + datasets::source_format_name(dataset_.metadata.source_format) + " | " +
                             std::to_string(dataset_.train.size()) + " | " + std::to_string(dataset_.test.size())),
            std::string::npos)
      << datasets_md;
  EXPECT_TRUE(fs::exists(out() / "scenes.tex"));
  EXPECT_TRUE(fs::exists(out() / "scenes.csv"));

  for (const char* plot : {"cdf_position_fixture-street", "cdf_rotation_fixture-street",
                           "map_fixture-street-beta-500", "training_fixture-street-learned-sigma"}) {
    for (const char* ext : {".png", ".svg", ".gp"}) {
      EXPECT_TRUE(fs::exists(out() / "plots" / (std::string(plot) + ext))) << plot << ext;
    }
    const auto size = datasets::read_image_size(out() / "plots" / (std::string(plot) + ".png"));
    ASSERT_TRUE(size.has_value()) << plot;
    EXPECT_EQ(size->first, 400u);
    EXPECT_EQ(size->second, 300u);
  }
  // What had no data is skipped with a message, in the output and the report.
  EXPECT_NE(r.output.find("beta250: no camera map: summary.json has no settings.dataset_dir"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("beta500: no training curves: summary.json has no settings.run_dir"),
            std::string::npos);
  const std::string index = read_file_bytes(out() / "index.md");
  EXPECT_NE(index.find("![Fixture Street, learned sigma: training curves](plots/training_fixture-street-learned-sigma.png)"),
            std::string::npos)
      << index;
  EXPECT_NE(index.find("beta250: no camera map"), std::string::npos);
  EXPECT_NE(read_file_bytes(out() / "index.html").find("data:image/png;base64,"), std::string::npos);
}

TEST_F(TablesCliTest, PerSceneThresholdOption) {
  const CommandResult r = run("tables --quiet --out '" + out().string() +
                              "' --threshold 'fixture street=0.6,5'" + evals({"beta500"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  // Within (0.6 m, 5 deg): frame_7 (0.5 m, 1 deg) only.
  EXPECT_NE(read_file_bytes(out() / "loss_functions_fixture-street.csv").find("accuracy_0.6m_5deg"),
            std::string::npos);
  EXPECT_NE(read_file_bytes(out() / "loss_functions_fixture-street.md").find("| β = 500 | 1.00 | 2.00 | 33.3% |"),
            std::string::npos);
}

TEST_F(TablesCliTest, ErrorsAreOneClearLine) {
  CommandResult r = run("tables --out '" + out().string() + "' '" + (tmp_.path() / "nope").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;

  std::ofstream(tmp_.path() / "evals" / "sigma" / "summary.json", std::ios::trunc) << "{\"count\": ";
  r = run("tables --out '" + out().string() + "'" + evals({"sigma"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("geomloss: error: " + (tmp_.path() / "evals" / "sigma" / "summary.json").string() +
                          ": line 1: JSON syntax"),
            std::string::npos)
      << r.output;

  r = run("tables --out '" + out().string() + "' --default-threshold 2" + evals({"beta500"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--default-threshold '2': expected POSITION_M,ROTATION_DEG"), std::string::npos)
      << r.output;

  r = run("tables --out '" + out().string() + "'" + evals({"beta500", "beta500"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("two evaluations of scene 'Fixture Street'"), std::string::npos) << r.output;
}

TEST_F(TablesCliTest, HelpExplainsEveryOption) {
  const CommandResult r = run("tables --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--out", "--paper", "--threshold", "--default-threshold", "--width",
                             "--height", "--max-map-points", "--quiet", "eval_dirs"}) {
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace geomloss::evaluation
