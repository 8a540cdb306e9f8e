// `geomloss import` end to end: runs the built binary (GEOMLOSS_BINARY, from CMake's
// $<TARGET_FILE:geomloss>) on the real COLMAP and Bundler sets ($GEOMLOSS_REALDATA, skipped
// when unset) and on bad paths, and checks the dataset folder, the exit code and the one
// error line.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"

#ifndef GEOMLOSS_BINARY
#error "GEOMLOSS_BINARY must name the geomloss executable"
#endif
#include "geomloss/testing/scenes.h"
#include "kapture_fixtures.h"

namespace geomloss::datasets {
namespace {

using namespace geomloss::sfm;

namespace fs = std::filesystem;

using geomloss::testing::TempDir;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

CommandResult run_geomloss(const std::string& args, const fs::path& tmp) {
  const fs::path out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  const std::string cmd = quote(GEOMLOSS_BINARY) + " " + args + " >" + quote(out.string()) + " 2>" +
                          quote(err.string());
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

fs::path realdata_or_skip() {
  const char* root = std::getenv("GEOMLOSS_REALDATA");
  if (root == nullptr || *root == '\0') return {};
  return fs::path(root);
}

#define REALDATA_OR_SKIP(var)                                                                     \
  const fs::path var = realdata_or_skip();                                                        \
  if (var.empty()) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data tests skipped"

TEST(sfm_import_cli, ColmapModelImportsAndReadsBack) {
  REALDATA_OR_SKIP(root);
  const fs::path model = root / "colmap-kermit" / "bin";
  if (!fs::is_directory(model)) GTEST_SKIP() << model << " does not exist";
  TempDir tmp("import_cli");
  const fs::path out = tmp.path() / "kermit";
  const CommandResult r = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                 quote(out.string()) + " --test-every 4",
                             tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("images 11 (train 8, test 3)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame offset"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped: nothing"), std::string::npos) << r.out;
  // Imported without --images and no photos where images_dir points: said, with the way to give them.
  EXPECT_NE(r.out.find("warning: 11 of 11 photos are not in images_dir"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("import again with --images DIR"), std::string::npos) << r.out;
  // The folder above the model folders (as COLMAP's sparse/ above 0/) names them and the one to give.
  const CommandResult above = run_geomloss("import --format colmap --input " + quote((root / "colmap-kermit").string()) +
                                               " --out " + quote((tmp.path() / "above").string()),
                                           tmp.path());
  EXPECT_NE(above.exit_code, 0);
  EXPECT_NE(above.err.find("it holds the model folders bin, txt: give " + (root / "colmap-kermit" / "bin").string()),
            std::string::npos)
      << above.err;
  for (const char* f : {"metadata.json", "train.txt", "test.txt", "model/cameras.bin", "model/images.bin",
                        "model/points3D.bin"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  // Sorted names, every 4th from the first to test.
  EXPECT_EQ(read_text(out / "test.txt"), "kermit000.jpg\nkermit004.jpg\nkermit008.jpg\n");
  const Dataset ds = read_dataset(out);
  const Scene source = read_colmap_model(model);
  ASSERT_EQ(ds.scene.images.size(), source.images.size());
  for (const auto& [id, image] : source.images) {
    EXPECT_EQ(ds.scene.images.at(id).q, image.q);
    EXPECT_EQ(ds.scene.images.at(id).t, image.t);
  }
  EXPECT_EQ(ds.scene.points3D.size(), source.points3D.size());
  EXPECT_EQ(ds.metadata.source_format, geomloss::datasets::SourceFormat::kColmap);
  EXPECT_EQ(ds.metadata.notes.at("split").find("i % 4 == 0") != std::string::npos, true);

  // A second import into the same folder is refused unless --overwrite.
  const CommandResult again = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                     quote(out.string()),
                                 tmp.path());
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("already holds a dataset"), std::string::npos) << again.err;
  const CommandResult forced = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                      quote(out.string()) + " --overwrite",
                                  tmp.path());
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(read_dataset(out).test.size(), 2u);  // default --test-every 8: kermit000, kermit008
}

// The real kermit reconstruction written as kapture (mapping/ + query/, records_data linking the
// real photos; then as one kapture), imported as a user would: labels equal COLMAP's, the photos
// decode through --images' check, the split is mapping/query or --test-every's, and the summary
// and errors say what they did.
TEST(sfm_import_cli, KaptureOfARealModelImportsAsTheModel) {
  REALDATA_OR_SKIP(root);
  const fs::path model = root / "colmap-kermit" / "bin", photos = root / "bundler-kermit" / "images";
  if (!fs::is_directory(model) || !fs::is_directory(photos)) GTEST_SKIP() << "colmap-kermit or bundler-kermit missing";
  TempDir tmp("import_cli_kapture");
  const Scene source = read_colmap_model(model);
  const auto query = [](const geomloss::sfm::Image& im) { return im.id % 3 == 0; };
  geomloss::testing::KaptureFixtureOptions o;
  geomloss::testing::write_kapture(source, tmp.path() / "k" / "mapping", o, [&](const auto& im) { return !query(im); },
                                   photos);
  o.reconstruction = false;
  geomloss::testing::write_kapture(source, tmp.path() / "k" / "query", o, query, photos);
  const fs::path out = tmp.path() / "d";
  CommandResult r = run_geomloss("import --format kapture --input " + quote((tmp.path() / "k").string()) + " --out " +
                                     quote(out.string()) + " --images " + quote(photos.string()),
                                 tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("images 11 (train 8, test 3)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mapping/ train, query/ test"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("11 listed images found in"), std::string::npos) << r.out;
  const Dataset ds = read_dataset(out);
  EXPECT_EQ(ds.metadata.source_format, geomloss::datasets::SourceFormat::kKapture);
  EXPECT_EQ(ds.metadata.units, "metres");
  for (const auto& [id, image] : source.images) {
    const auto it = std::find_if(ds.scene.images.begin(), ds.scene.images.end(),
                                 [&](const auto& kv) { return kv.second.name == image.name; });
    ASSERT_NE(it, ds.scene.images.end()) << image.name;
    EXPECT_LT((it->second.centre() - image.centre()).norm(), 1e-9) << image.name;
    const bool in_test = std::find(ds.test.begin(), ds.test.end(), it->first) != ds.test.end();
    EXPECT_EQ(in_test, query(image)) << image.name;
  }
  const CommandResult inspect = run_geomloss("inspect " + quote(out.string()), tmp.path());
  EXPECT_NE(inspect.out.find("Units: metres"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("Cameras: 1\n"), std::string::npos) << "mapping's and query's cam1 are one camera\n" << inspect.out;

  // mapping/ and query/ give the split: a test list is refused, saying so.
  geomloss::testing::write_file(tmp.path() / "list.txt", "kermit000.jpg\n");
  r = run_geomloss("import --format kapture --input " + quote((tmp.path() / "k").string()) + " --out " +
                       quote((tmp.path() / "d2").string()) + " --test-list " + quote((tmp.path() / "list.txt").string()),
                   tmp.path());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("which give the split: --test-list is for a folder that is one kapture"), std::string::npos) << r.err;

  // One kapture (the mapping part alone, all 11 images) takes --test-every as a COLMAP model does.
  o.reconstruction = true;
  geomloss::testing::write_kapture(source, tmp.path() / "one", o, {}, photos);
  r = run_geomloss("import --format kapture --input " + quote((tmp.path() / "one").string()) + " --out " +
                       quote((tmp.path() / "d3").string()) + " --test-every 4",
                   tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(tmp.path() / "d3" / "test.txt"), "kermit000.jpg\nkermit004.jpg\nkermit008.jpg\n");
  EXPECT_EQ(read_dataset(tmp.path() / "d3").scene.points3D.size(), source.points3D.size());

  // A broken line names the file and the line.
  geomloss::testing::write_file(tmp.path() / "one" / "sensors" / "trajectories.txt", "1001, cam1, 1, 0, 0, 0, 0, 0\n");
  r = run_geomloss("import --format kapture --input " + quote((tmp.path() / "one").string()) + " --out " +
                       quote((tmp.path() / "d4").string()),
                   tmp.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("trajectories.txt: line 1: expected 9 fields"), std::string::npos) << r.err;
}

// A dataset imported without test images: the commands that need them say which split of which
// dataset is empty and how to make one, not an internal message ("summarize: no results").
TEST(sfm_import_cli, AnEmptyTestSplitIsNamedByTheCommandsThatNeedIt) {
  REALDATA_OR_SKIP(root);
  const fs::path model = root / "colmap-kermit" / "bin";
  if (!fs::is_directory(model)) GTEST_SKIP() << model << " does not exist";
  TempDir tmp("import_cli_empty");
  const fs::path out = tmp.path() / "kermit";
  const CommandResult imported = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                                  quote(out.string()) + " --test-every 0",
                                              tmp.path());
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("warning: the test split is empty"), std::string::npos) << imported.out;
  for (const std::string command : {"eval --mean-pose", "localize --retrieval", "localize"}) {
    const CommandResult r = run_geomloss(command + " --data " + quote(out.string()) + " --out " +
                                             quote((tmp.path() / "eval").string()),
                                         tmp.path());
    EXPECT_NE(r.exit_code, 0) << command;
    EXPECT_NE(r.err.find("the test split of the dataset " + out.string() + " is empty"), std::string::npos)
        << command << ": " << r.err;
    EXPECT_NE(r.err.find("--test-every N"), std::string::npos) << command << ": " << r.err;
    EXPECT_EQ(r.err.find("summarize"), std::string::npos) << command << ": " << r.err;
  }
}

// A COLMAP model has no scale: its lengths print as "units" (eval, localize, tables, with a note
// saying so), until an import gives one. --scale-from puts the two named cameras exactly that far
// apart, --scale multiplies every centre and point (checked against the unscaled import read back),
// and either makes the units metres, recorded in metadata.json (and so the fingerprint) and shown by
// inspect.
TEST(sfm_import_cli, UnitsAreTheModelsUntilAnImportGivesAScale) {
  REALDATA_OR_SKIP(root);
  const fs::path model = root / "colmap-kermit" / "bin";
  if (!fs::is_directory(model)) GTEST_SKIP() << model << " does not exist";
  TempDir tmp("import_cli_units");
  const auto import_with = [&](const std::string& name, const std::string& extra) {
    const fs::path out = tmp.path() / name;
    const CommandResult r = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                             quote(out.string()) + " --test-every 4 --images " +
                                             quote((root / "bundler-kermit" / "images").string()) + " " + extra,
                                         tmp.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return std::make_pair(out, r);
  };
  const auto [plain, plain_run] = import_with("plain", "");
  EXPECT_NE(plain_run.out.find("units: unknown (the model's own scale)"), std::string::npos) << plain_run.out;
  const CommandResult eval = run_geomloss(
      "eval --mean-pose --data " + quote(plain.string()) + " --out " + quote((tmp.path() / "e").string()), tmp.path());
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_NE(eval.out.find(" units, "), std::string::npos) << eval.out;
  EXPECT_EQ(eval.out.find(" m, "), std::string::npos) << eval.out;
  const std::string localize = "localize --retrieval --data " + quote(plain.string()) + " --out " +
                               quote((tmp.path() / "r").string());
  const CommandResult retrieval = run_geomloss(localize, tmp.path());
  ASSERT_EQ(retrieval.exit_code, 0) << retrieval.err;
  EXPECT_NE(retrieval.out.find(" units, "), std::string::npos) << retrieval.out;
  // The folder now holds an evaluation: refused before any work, naming --overwrite, which replaces it.
  const CommandResult again = run_geomloss(localize, tmp.path());
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("already holds an evaluation"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("pass --overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(run_geomloss(localize + " --overwrite", tmp.path()).exit_code, 0);
  const CommandResult tables = run_geomloss("tables " + quote((tmp.path() / "e").string()) + " " +
                                                quote((tmp.path() / "r").string()) + " --out " +
                                                quote((tmp.path() / "t").string()),
                                            tmp.path());
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  EXPECT_NE(read_text(tmp.path() / "t" / "scenes.md").find(" units, "), std::string::npos);
  EXPECT_NE(read_text(tmp.path() / "t" / "plots" / "cdf_position_plain.gp").find("position error (units)"),
            std::string::npos);
  EXPECT_NE(read_text(tmp.path() / "e" / "summary.json").find("\"units\": \"unknown\""), std::string::npos);

  // --scale-from: the two cameras exactly 2.5 m apart.
  const auto [from, from_run] = import_with("from", "--scale-from kermit000.jpg kermit010.jpg 2.5");
  const Dataset a = read_dataset(from);
  EXPECT_EQ(a.metadata.units, "metres");
  ASSERT_TRUE(a.metadata.scale.has_value());
  Eigen::Vector3d c0, c10;
  for (const auto& [id, image] : a.scene.images) {
    if (image.name == "kermit000.jpg") c0 = image.centre();
    if (image.name == "kermit010.jpg") c10 = image.centre();
  }
  EXPECT_NEAR((c0 - c10).norm(), 2.5, 1e-9);
  const CommandResult metric = run_geomloss(
      "eval --mean-pose --data " + quote(from.string()) + " --out " + quote((tmp.path() / "em").string()), tmp.path());
  EXPECT_NE(metric.out.find(" m, "), std::string::npos) << metric.out;
  EXPECT_EQ(metric.out.find(" units, "), std::string::npos) << metric.out;
  const CommandResult inspect = run_geomloss("inspect " + quote(from.string()), tmp.path());
  EXPECT_NE(inspect.out.find("Units: metres (every centre and point x"), std::string::npos) << inspect.out;
  EXPECT_NE(run_geomloss("inspect " + quote(plain.string()), tmp.path()).out.find("Units: unknown"), std::string::npos);

  // --scale 2: every centre and point twice the unscaled import's; another fingerprint.
  const auto [twice, twice_run] = import_with("twice", "--scale 2");
  const Dataset p = read_dataset(plain), t = read_dataset(twice);
  ASSERT_EQ(p.scene.images.size(), t.scene.images.size());
  for (const auto& [id, image] : p.scene.images) {
    EXPECT_LT((2 * image.centre() - t.scene.images.at(id).centre()).norm(), 1e-9) << image.name;
  }
  for (const auto& [id, point] : p.scene.points3D) EXPECT_LT((2 * point.xyz - t.scene.points3D.at(id).xyz).norm(), 1e-9);
  EXPECT_EQ(t.metadata.scale, 2.0);
  EXPECT_NE(dataset_fingerprint(p), dataset_fingerprint(t));

  // Refused: both options, an image the model lacks, a distance that is not positive.
  for (const std::string bad : {"--scale 2 --scale-from kermit000.jpg kermit010.jpg 2.5",
                                "--scale-from kermit000.jpg nope.jpg 2.5", "--scale-from kermit000.jpg kermit010.jpg 0",
                                "--scale -1"}) {
    const CommandResult r = run_geomloss("import --format colmap --input " + quote(model.string()) + " --out " +
                                             quote((tmp.path() / "bad").string()) + " " + bad,
                                         tmp.path());
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.err.find("--scale"), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(tmp.path() / "bad" / "metadata.json")) << bad;
  }
}

// The split is given one way: --test-list and --test-every together are refused before anything
// is read (it used to take the list silently).
TEST(sfm_import_cli, TestListAndTestEveryExcludeEachOther) {
  TempDir tmp("import_cli_excludes");
  const CommandResult r = run_geomloss("import --format colmap --input " + quote((tmp.path() / "model").string()) +
                                           " --out " + quote((tmp.path() / "out").string()) +
                                           " --test-every 5 --test-list " + quote((tmp.path() / "test.txt").string()),
                                       tmp.path());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--test-list"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("excludes --test-every"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "out"));
}

TEST(sfm_import_cli, BundlerWithListReportsUnregisteredCameras) {
  REALDATA_OR_SKIP(root);
  const fs::path set = root / "bundler-kermit";
  if (!fs::is_directory(set)) GTEST_SKIP() << set << " does not exist";
  TempDir tmp("import_cli");
  std::ofstream(tmp.path() / "list.txt") << [] {
    std::string s;
    for (int i = 0; i <= 10; ++i) s += "kermit" + std::string(i < 10 ? "00" : "0") + std::to_string(i) + ".jpg\n";
    return s;
  }();
  const CommandResult r = run_geomloss("import --format bundler --input " + quote((set / "bundle.out").string()) +
                                 " --list " + quote((tmp.path() / "list.txt").string()) + " --images " +
                                 quote((set / "images").string()) + " --out " + quote((tmp.path() / "ds").string()),
                             tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("skipped: 2 x unregistered camera"), std::string::npos) << r.out;
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_EQ(ds.scene.images.size(), 9u);
  EXPECT_EQ(ds.metadata.skipped.at("unregistered camera"), 2u);
  // Sizes read from the JPEGs give the principal point.
  const Camera& cam = ds.scene.cameras.begin()->second;
  EXPECT_EQ(cam.width, 640u);
  EXPECT_EQ(cam.params[1], 320);
}

TEST(sfm_import_cli, BadInputIsOneErrorLineAndNonZeroExit) {
  TempDir tmp("import_cli");
  const CommandResult r = run_geomloss("import --format colmap --input " + quote((tmp.path() / "no_such_model").string()) +
                                 " --out " + quote((tmp.path() / "ds").string()),
                             tmp.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("geomloss: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("no_such_model"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "ds"));

  // A bad line in a label file names the file and the line.
  const fs::path scene = tmp.path() / "ShopFacade";
  fs::create_directories(scene);
  std::ofstream(scene / "dataset_train.txt") << "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n"
                                                 "seq1/a.png 1 2 3 1 0 0 0\nseq1/b.png 1 2 3 1 0 0\n";
  std::ofstream(scene / "dataset_test.txt") << "Visual Landmark Dataset V1\n";
  const CommandResult c = run_geomloss("import --format cambridge --input " + quote(scene.string()) + " --out " +
                                 quote((tmp.path() / "ds2").string()),
                             tmp.path());
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("dataset_train.txt: line 5: "), std::string::npos) << c.err;
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;

  // An unknown format is a usage error (CLI11), also non-zero.
  const CommandResult f = run_geomloss("import --format ply --input x --out y", tmp.path());
  EXPECT_NE(f.exit_code, 0);
}

TEST(sfm_import_cli, CambridgeFixtureImports) {
  REALDATA_OR_SKIP(root);
  const fs::path scene = root / "cambridge-labels-modified" / "ShopFacade";
  if (!fs::is_directory(scene)) GTEST_SKIP() << scene << " does not exist";
  TempDir tmp("import_cli");
  const CommandResult r = run_geomloss("import --format cambridge --input " + quote(scene.string()) + " --out " +
                                 quote((tmp.path() / "ds").string()),
                             tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("images 334 (train 231, test 103)"), std::string::npos) << r.out;
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_EQ(ds.metadata.units, "metres");
  EXPECT_EQ(ds.images_path(), fs::absolute(scene).lexically_normal());
}

}  // namespace
}  // namespace geomloss::datasets
