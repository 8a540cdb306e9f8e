// The "loss functions" and "scenes" tables (tables.h) rendered from known numbers, compared
// with the expected Markdown, LaTeX and CSV text; the paper data file reader.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <map>

#include "geomloss/testing/evaluations.h"
#include "geomloss/evaluation/tables.h"

namespace geomloss::evaluation {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

TableRun run(const std::string& scene, const std::string& method, const std::string& label,
             double x, double q, double accuracy_2m_5deg, bool converged = true,
             std::optional<double> beta = std::nullopt) {
  TableRun r;
  r.dir = "evals/" + scene + "-" + label;
  r.info.scene = scene;
  r.info.method = method;
  r.info.method_label = label;
  r.info.converged = converged;
  r.beta = beta;
  r.summary.count = 10;
  r.summary.median_position_m = x;
  r.summary.median_rotation_deg = q;
  r.summary.accuracy = {{{2, 5}, accuracy_2m_5deg}};
  return r;
}

PaperEntry entry(const std::string& table, const std::string& scene, const std::string& method,
                 std::optional<double> beta, const std::string& quantity,
                 std::optional<double> value) {
  PaperEntry e;
  e.table = table;
  e.row = "row";
  e.column = "col " + method;
  e.scene = scene;
  e.method = method;
  e.beta = beta;
  e.quantity = quantity;
  if (quantity == "accuracy") e.threshold = Threshold{2, 5};
  e.value = value;
  e.not_converged = !value.has_value();
  return e;
}

// Made-up reference numbers (9.xx so they cannot be mistaken for the paper's).
PaperResults test_paper() {
  PaperResults p;
  p.paper = "TEST PAPER";
  p.entries = {
      entry("Table 2", "Kings College", "beta", 250, "median_position_m", 9.01),
      entry("Table 2", "Kings College", "beta", 250, "median_rotation_deg", 9.02),
      entry("Table 2", "Kings College", "beta", 250, "accuracy", 0.5),
      entry("Table 2", "King's College", "sigma", std::nullopt, "median_position_m", std::nullopt),
      entry("Table 3", "King's College", "sigma", std::nullopt, "median_position_m", 9.11),
      entry("Table 3", "King's College", "sigma", std::nullopt, "median_rotation_deg", 9.12),
      entry("Table 4", "Dubrovnik", "baseline", std::nullopt, "median_position_m", 9.21),
      entry("Table 4", "Dubrovnik", "baseline", std::nullopt, "median_rotation_deg", 9.22),
  };
  return p;
}

std::vector<TableRun> test_runs() {
  return {
      run("KingsCollege", "beta", "beta = 500", 1.5, 2.25, 0.6, true, 500),
      run("KingsCollege", "sigma+reprojection", "sigma then reprojection", 0.88, 1.04, 0.8),
      run("KingsCollege", "beta", "beta = 250", 7, 7, 0, false, 250),
      run("KingsCollege", "sigma", "learned sigma", 0.99, 1.064, 0.75),
      run("KingsCollege", "beta", "beta = 1000", 1.25, 3.5, 0.55, true, 1000),
      run("Dubrovnik", "baseline", "Active Search", 0.5, std::numeric_limits<double>::infinity(),
          0.9),
  };
}

TEST(evaluation_tables, LossFunctionTableMarkdown) {
  const auto tables = loss_function_tables(test_runs(), test_paper());
  ASSERT_EQ(tables.size(), 1u);  // Dubrovnik has only a baseline: no loss-functions table
  EXPECT_EQ(to_markdown(tables[0]),
            "### Loss functions: KingsCollege\n"
            "\n"
            "| loss | median x (m) | median q (°) | accuracy (< 2 m, 5°) | median x (m), reported in "
            "the paper | median q (°), reported in the paper | accuracy (< 2 m, 5°), reported in "
            "the paper |\n"
            "|---|---:|---:|---:|---:|---:|---:|\n"
            "| β = 250 | does not converge | does not converge | does not converge | 9.01 | 9.02 "
            "| 50.0% |\n"
            "| β = 500 | 1.50 | 2.25 | 60.0% | -- | -- | -- |\n"
            "| β = 1000 | 1.25 | 3.50 | 55.0% | -- | -- | -- |\n"
            "| learned σ | 0.99 | 1.06 | 75.0% | does not converge | does not converge | does not "
            "converge |\n"
            "| σ then reprojection | 0.88 | 1.04 | 80.0% | -- | -- | -- |\n"
            "\n"
            "_Columns marked \"reported in the paper\" hold the numbers published in TEST PAPER, "
            "Table 2; \"--\" where the paper gives none._\n");
}

TEST(evaluation_tables, LossFunctionTableLatexAndCsv) {
  std::vector<TableRun> runs = {run("Shop_Facade", "beta", "beta = 500", 1.5, 2.25, 0.6, true, 500),
                                run("Shop_Facade", "reprojection", "r", 1, 2, 0.5, false)};
  const auto tables = loss_function_tables(runs, test_paper());
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(to_latex(tables[0]),
            "\\begin{table}[t]\n"
            "\\centering\n"
            "\\caption{Loss functions: Shop\\_Facade}\n"
            "\\begin{tabular}{lcccccc}\n"
            "\\hline\n"
            "loss & median $x$ (m) & median $q$ ($^\\circ$) & accuracy ($<$ 2m, 5$^\\circ$) & median "
            "$x$ (m), reported in the paper & median $q$ ($^\\circ$), reported in the paper & "
            "accuracy ($<$ 2m, 5$^\\circ$), reported in the paper \\\\\n"
            "\\hline\n"
            "$\\beta = 500$ & 1.50 & 2.25 & 60.0\\% & -- & -- & -- \\\\\n"
            "reprojection from scratch & \\multicolumn{3}{c}{does not converge} & -- & -- & -- "
            "\\\\\n"
            "\\hline\n"
            "\\end{tabular}\n"
            "\\par{\\footnotesize Columns marked \"reported in the paper\" hold the numbers "
            "published in TEST PAPER, Table 2; \"--\" where the paper gives none.}\n"
            "\\end{table}\n");
  EXPECT_EQ(to_csv(tables[0]),
            "loss,median_position_m,median_rotation_deg,accuracy_2m_5deg,paper_median_position_m,"
            "paper_median_rotation_deg,paper_accuracy_2m_5deg\n"
            "beta = 500,1.5,2.25,0.6,--,--,--\n"
            "reprojection from scratch,does not converge,does not converge,does not converge,--,"
            "--,--\n");
}

TEST(evaluation_tables, SceneThresholdComesFromOptionsThenTheDatasetThenThePaperThenDefault) {
  PaperResults paper = test_paper();  // Kings College: an accuracy at (2, 5)
  paper.entries.push_back(entry("Table 2", "Dubrovnik", "sigma", std::nullopt, "accuracy", 0.4));
  paper.entries.back().threshold = Threshold{10, 10};
  TableOptions options;
  options.scene_thresholds[scene_key("Heads")] = {0.25, 2};
  std::vector<TableRun> runs = {run("Heads", "sigma", "s", 1, 1, 0), run("Chess", "sigma", "s", 1, 1, 0),
                                run("Dubrovnik", "sigma", "s", 1, 1, 0)};
  runs[0].dataset_threshold = Threshold{0.05, 5};  // the option wins over the dataset
  runs[1].dataset_threshold = Threshold{0.05, 5};
  EXPECT_EQ(scene_threshold("heads", runs, paper, options).position_m, 0.25);
  EXPECT_EQ(scene_threshold("chess", runs, paper, options).position_m, 0.05);
  EXPECT_EQ(scene_threshold("Dubrovnik", runs, paper, options).position_m, 10);
  EXPECT_EQ(scene_threshold("KingsCollege", runs, paper, options).position_m, 2);
  EXPECT_EQ(scene_threshold("Street", runs, paper, options).position_m, 2);  // the default
  options.default_threshold = {3, 7};
  EXPECT_EQ(scene_threshold("Street", runs, paper, options).rotation_deg, 7);
  paper.entries.push_back(entry("Table 2", "Chess", "sigma", std::nullopt, "accuracy", 0.4));
  paper.entries.back().threshold = Threshold{0.5, 5};
  EXPECT_EQ(scene_threshold("chess", runs, paper, options).position_m, 0.05);  // the dataset's before the paper's
  // A threshold summary.json lacks is computed from the per-image errors.
  TableRun r = run("Chess", "sigma", "s", 0.3, 3, 0.6);
  PoseResult near, far;
  near.image = "a";
  far.image = "b";
  far.predicted_centre = Eigen::Vector3d(1, 0, 0);
  r.results = {near, far};
  options.scene_thresholds[scene_key("Chess")] = {0.5, 5};
  const auto tables = loss_function_tables({r}, paper, options);
  EXPECT_NE(to_markdown(tables[0]).find("| learned σ | 0.30 | 3.00 | 50.0% |"), std::string::npos)
      << to_markdown(tables[0]);
}

TEST(evaluation_tables, ScenesTableMarkdownAndCsv) {
  PaperResults paper = test_paper();
  PaperEntry area = entry("Table 3", "King's College", "", std::nullopt, "area_m2", 5600);
  paper.entries.push_back(area);
  const Table t = scenes_table(test_runs(), paper);
  EXPECT_EQ(to_markdown(t),
            "### Scenes: median position and rotation error\n"
            "\n"
            "| scene | area or volume, reported in the paper | β weight | β weight, reported in the paper | "
            "learned σ | reported in the paper: col sigma | σ then reprojection | σ then reprojection, reported "
            "in the paper | baseline (structure-based) | reported in the paper: row |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
            "| KingsCollege | 5600 m² | 1.25 m, 3.50° | -- | 0.99 m, 1.06° | 9.11 m, 9.12° | 0.88 m, 1.04° | "
            "-- | -- | -- |\n"
            "| Dubrovnik | -- | -- | -- | -- | -- | -- | -- | 0.50 m, inf° | 9.21 m, 9.22° |\n"
            "\n"
            "_KingsCollege, beta: the best of 3 runs is shown, beta = 1000 "
            "(evals/KingsCollege-beta = 1000)._\n"
            "\n"
            "_Columns marked \"reported in the paper\" hold the numbers published in TEST PAPER, "
            "Tables 3 and 4; \"--\" where the paper gives none._\n");
  const std::string csv = to_csv(t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "scene,paper_area_or_volume,beta_median_position_m,beta_median_rotation_deg,paper_beta_median_position_m,"
            "paper_beta_median_rotation_deg,sigma_median_position_m,sigma_median_rotation_deg,"
            "paper_sigma_median_position_m,paper_sigma_median_rotation_deg,"
            "sigma+reprojection_median_position_m,sigma+reprojection_median_rotation_deg,"
            "paper_sigma+reprojection_median_position_m,"
            "paper_sigma+reprojection_median_rotation_deg,baseline_median_position_m,"
            "baseline_median_rotation_deg,paper_baseline_median_position_m,"
            "paper_baseline_median_rotation_deg");
  EXPECT_NE(csv.find("\nDubrovnik,--,--,--,--,--,--,--,--,--,--,--,--,--,0.5,inf,9.21,9.22\n"),
            std::string::npos)
      << csv;
  // LaTeX of the paper's symbols needs no package.
  EXPECT_NE(to_latex(t).find("5600 m$^2$"), std::string::npos) << to_latex(t);
}

TEST(evaluation_tables, ScenesTableWithThePapersOtherScenesAndColumns) {
  PaperResults paper = test_paper();
  // Shop Facade: a Table 3 scene without runs, reported for sigma; Old Hospital only for a
  // method of the paper's without a run here (its own column); King's College has runs (no
  // second row).
  paper.entries.push_back(entry("Table 3", "Shop Facade", "sigma", std::nullopt, "median_position_m", 1.5));
  paper.entries.push_back(entry("Table 3", "Shop Facade", "sigma", std::nullopt, "median_rotation_deg", 2.5));
  paper.entries.push_back(entry("Table 3", "Old Hospital", "spatial-lstm", std::nullopt, "median_position_m", 2));
  paper.entries.push_back(entry("Table 3", "Old Hospital", "spatial-lstm", std::nullopt, "median_rotation_deg", 3));
  TableOptions options;
  options.paper_only_scenes = true;
  const std::string md = to_markdown(scenes_table(test_runs(), paper, options));
  EXPECT_NE(md.find("| baseline (structure-based) | reported in the paper: row | reported in the paper: col "
                    "spatial-lstm |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Dubrovnik | -- | -- | -- | -- | -- | -- | -- | 0.50 m, inf° | 9.21 m, 9.22° | -- |\n"
                    "| Shop Facade | -- | -- | -- | -- | 1.50 m, 2.50° | -- | -- | -- | -- | -- |\n"
                    "| Old Hospital | -- | -- | -- | -- | -- | -- | -- | -- | -- | 2.00 m, 3.00° |\n\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| King's College |"), std::string::npos) << md;
  EXPECT_NE(md.find("_The last 2 rows are scenes of the paper with no evaluation here: only their"), std::string::npos)
      << md;
  // Off by default: the same runs give no paper-only row, but the paper's column stays.
  const std::string plain = to_markdown(scenes_table(test_runs(), paper));
  EXPECT_EQ(plain.find("Shop Facade"), std::string::npos);
  EXPECT_NE(plain.find("col spatial-lstm"), std::string::npos);
}

TEST(evaluation_tables, MeanMedianTableForTheScenesOfTable4) {
  PaperResults paper = test_paper();
  for (const auto& [q, v] : std::vector<std::pair<std::string, double>>{
           {"mean_position_m", 40}, {"median_position_m", 7.9}, {"mean_rotation_deg", 11.2}}) {
    paper.entries.push_back(entry("Table 4", "Dubrovnik", "sigma+reprojection", std::nullopt, q, v));
    paper.entries.back().row = "PoseNet (this work)";
  }
  paper.entries.push_back(entry("Table 4", "Dubrovnik", "p2f", std::nullopt, "median_position_m", 9.3));
  paper.entries.back().row = "P2F";
  std::vector<TableRun> runs = test_runs();
  runs.back().summary.mean_position_m = 1.25;
  runs.back().summary.mean_rotation_deg = std::numeric_limits<double>::infinity();
  const std::vector<Table> tables = mean_median_tables(runs, paper);
  ASSERT_EQ(tables.size(), 1u);  // King's College is not in Table 4
  EXPECT_EQ(to_markdown(tables[0]),
            "### Mean and median errors: Dubrovnik\n"
            "\n"
            "| method | mean x (m) | median x (m) | mean q (°) | median q (°) |\n"
            "|---|---:|---:|---:|---:|\n"
            "| Active Search | 1.25 | 0.50 | inf | inf |\n"
            "| row (paper) | -- | 9.21 | -- | 9.22 |\n"
            "| PoseNet (this work) (paper) | 40.00 | 7.90 | 11.20 | -- |\n"
            "| P2F (paper) | -- | 9.30 | -- | -- |\n"
            "\n"
            "_Rows marked (paper) are the paper's Table 4 (TEST PAPER); a mean is infinite when an image failed._\n");
}

TEST(evaluation_tables, DatasetsTableBesideTable1) {
  PaperResults paper;
  paper.paper = "P";
  for (const auto& [q, v] : std::vector<std::pair<std::string, double>>{
           {"scenes", 6}, {"train_images", 8380}, {"test_images", 4841}, {"points_3d", 2097191}}) {
    PaperEntry e = entry("Table 1", "Cambridge Landmarks", "", std::nullopt, q, v);
    paper.entries.push_back(e);
  }
  DatasetRow kings{"kings", {}}, synthetic{"street", {}};
  kings.metadata.source_format = datasets::SourceFormat::kCambridge;
  kings.metadata.counts.train = 1220;
  kings.metadata.counts.test = 343;
  kings.metadata.counts.points = 503;
  synthetic.metadata.source_format = datasets::SourceFormat::kSynthetic;
  const Table t = datasets_table({kings, synthetic}, paper);
  const std::string md = to_markdown(t);
  EXPECT_NE(md.find("| kings | cambridge | 1220 | 343 | 503 | Cambridge Landmarks | 6 | 8380 | 4841 | 2097191 |\n"
                    "| street | synthetic | 0 | 0 | 0 | -- | -- | -- | -- | -- |\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(paper_dataset_name(datasets::SourceFormat::kDubrovnik), "Dubrovnik 6K");
  EXPECT_EQ(paper_dataset_name(datasets::SourceFormat::kSevenScenes), "7 Scenes");
}

TEST(evaluation_tables, ScenesTableShowsDoesNotConvergeWhenNoRunConverged) {
  const Table t = scenes_table({run("Street", "reprojection", "r", 1, 1, 0, false)}, test_paper());
  EXPECT_NE(to_markdown(t).find("| Street | -- | does not converge | -- |"), std::string::npos)
      << to_markdown(t);
  EXPECT_NE(to_csv(t).find("Street,--,does not converge,does not converge,--,--"), std::string::npos);
}

TEST(evaluation_tables, DuplicateRunsAreRejected) {
  std::vector<TableRun> runs = test_runs();
  runs.push_back(runs[0]);
  EXPECT_THROW(loss_function_tables(runs, test_paper()), std::invalid_argument);
  EXPECT_THROW(scenes_table(runs, test_paper()), std::invalid_argument);
}

TEST(evaluation_tables, MarkdownEscapesPipes) {
  Table t;
  t.title = "a|b";
  t.header = {plain_cell("x|y")};
  t.rows = {{plain_cell("1")}};
  EXPECT_EQ(to_markdown(t), "### a|b\n\n| x\\|y |\n|---|\n| 1 |\n");
  t.rows = {{plain_cell("1"), plain_cell("2")}};
  EXPECT_THROW(to_markdown(t), std::invalid_argument);  // more cells than the header
}

TEST(evaluation_tables, LoadTableRunFromAnEvalDir) {
  TempDir tmp("tables");
  const datasets::Dataset dataset = testing::make_fixture_dataset(tmp.path() / "data");
  const std::vector<Prediction> results = {testing::prediction_for(dataset, "frame_7.png", 0.5, 1),
                                           testing::prediction_for(dataset, "frame_8.png", 3, 4),
                                           testing::prediction_for(dataset, "frame_1.png", 1, 10)};
  write_eval_dir(tmp.path() / "eval", dataset, results,
                 testing::make_info("beta", "beta = 250", "fixture", true, {{"beta", 250}}), 5);
  const TableRun r = load_table_run(tmp.path() / "eval");
  EXPECT_EQ(r.info.scene, "fixture");
  EXPECT_EQ(r.beta, 250.0);
  EXPECT_DOUBLE_EQ(r.summary.median_position_m, 1.0);
  EXPECT_EQ(r.results.size(), 3u);
  // Accuracy within (2 m, 5 deg): frame_7 only (frame_8 is 3 m off, frame_1 10 degrees).
  const auto tables = loss_function_tables({r}, PaperResults{});
  EXPECT_NE(to_csv(tables[0]).find("\nbeta = 250,1,4,0.333333333,--,--,--\n"), std::string::npos)
      << to_csv(tables[0]);

  write_eval_dir(tmp.path() / "eval", dataset, results,
                 testing::make_info("beta", "beta = 250"), 5);  // no settings.beta
  EXPECT_THROW(load_table_run(tmp.path() / "eval"), sfm::FormatError);
}

TEST(evaluation_tables, ThePaperDataFileParses) {
  const PaperResults paper = read_paper_results(default_paper_results_path());
  EXPECT_NE(paper.paper.find("Kendall"), std::string::npos);
  std::map<std::string, int> per_table;
  for (const PaperEntry& e : paper.entries) ++per_table[e.table];
  // Every cell of Tables 1-4 and Figure 2 that holds a number (paper_results_tex_test checks
  // each against the .tex): Table 1 3 rows x (4 counts + area) less 7 Scenes' "-" points;
  // Table 2 4 rows x 6; Table 3 13 areas + 71 pose cells x 2; Table 4 10; Figure 2 2 x 6.
  EXPECT_EQ(per_table, (std::map<std::string, int>{
                           {"Figure 2", 12}, {"Table 1", 14}, {"Table 2", 24}, {"Table 3", 155}, {"Table 4", 10}}));
  ASSERT_TRUE(paper.accuracy_threshold("KingsCollege"));
  EXPECT_EQ(paper.accuracy_threshold("KingsCollege")->position_m, 2);
  EXPECT_EQ(paper.accuracy_threshold("Dubrovnik 6K")->rotation_deg, 10);
}

TEST(evaluation_tables, PaperDataFileErrorsNameTheEntry) {
  TempDir tmp("paper");
  const fs::path file = tmp.path() / "paper.json";
  const std::string good = R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma",
     "quantity": "median_position_m", "value": 1.5})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma", "beta": 500, "quantity": "median_position_m", "value": 1.5})",
       "entries[1]: only a \"beta\" entry has a \"beta\""},
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "beta", "beta": "500", "quantity": "median_position_m", "value": 1.5})",
       "entries[1]: key 'beta': expected a finite number"},
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma", "quantity": "median_position_m", "value": 1.5, "sources": ["x"]})",
       "entries[1]: unknown key 'sources'"},
      {R"({"table": "Table 1", "row": "r", "column": "c", "scene": "s", "method": "sigma", "quantity": "train_images", "value": 5})",
       "entries[1]: quantity 'train_images' is a fact of the dataset or scene: it takes no \"method\""},
      {R"({"table": "Table 1", "row": "r", "column": "c", "scene": "s", "quantity": "train_images", "value": 5.5})",
       "entries[1]: a count is a non-negative integer"},
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma", "quantity": "accuracy", "threshold": {"position_m": 2, "rotation_deg": 5}, "value": 65})",
       "entries[1]: an accuracy is a fraction in [0, 1]"},
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma", "quantity": "median_position_m", "value": 1, "text": "1"})",
       "entries[1]: expected exactly one of"},
      {R"({"table": "Table 1", "row": "r", "column": "c", "scene": "s", "quantity": "spatial_extent", "value": 1})",
       "entries[1]: a spatial_extent holds a \"text\""},
      {R"({"table": "Table 2", "row": "", "column": "c", "scene": "s", "method": "sigma", "quantity": "median_position_m", "value": 1})",
       "entries[1]: key 'row': expected a non-empty string"},
      {R"({"table": "Table 2", "row": "r", "column": "c", "scene": "s", "method": "sigma", "quantity": "median", "value": 1})",
       "entries[1]: quantity 'median': expected one of"},
  };
  for (const auto& [bad, expected] : cases) {
    std::ofstream(file) << R"({"geomloss_paper_results": 2, "paper": "P", "entries": [)" << good << ",\n" << bad << "]}";
    try {
      read_paper_results(file);
      ADD_FAILURE() << "expected a FormatError for " << bad;
    } catch (const sfm::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  std::ofstream(file) << R"({"geomloss_paper_results": 2, "paper": "P", "status": "partly", "entries": []})";
  EXPECT_THROW(read_paper_results(file), sfm::FormatError);
  std::ofstream(file) << R"({"geomloss_paper_results": 1, "paper": "P", "entries": []})";
  EXPECT_THROW(read_paper_results(file), sfm::FormatError);
}

}  // namespace
}  // namespace geomloss::evaluation
