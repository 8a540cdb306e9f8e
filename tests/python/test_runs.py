#!/usr/bin/env python3
"""Trained runs from Python and predictions made elsewhere, against `geomloss eval`:

- `geomloss export` writes TorchScript that plain torch.jit.load reads, and geomloss.load_run
  returns the same network: both predict what `geomloss eval` reports, image by image;
- `geomloss predict` on a folder of photos gives those poses as CSV and COLMAP images.txt;
- `geomloss eval --predictions` of either file (or of poses written by this test) gives eval's
  own per-image errors, counts images the file leaves out as failed, and names the file and line
  of an image that is not in the split; the evaluation reaches `geomloss tables`.
Needs GEOMLOSS_BIN_DIR; exits 77 without torch.
"""
import csv
import json
import os
import shutil
import sys
import unittest

try:
    import torch
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"SKIPPED: python3-torch is not installed for {sys.executable} ({error})")
    sys.exit(77)

import geomloss
import fixtures

TMP = DATA = RUN = EVAL = None


def setUpModule():
    global TMP, DATA, RUN, EVAL
    torch.set_num_threads(2)
    TMP = fixtures.TempDir("geomloss_py_runs_")
    DATA = fixtures.synthetic_street(os.path.join(TMP.path, "street"))
    RUN = os.path.join(TMP.path, "run")
    fixtures.run("train", "--data", DATA, "--out", RUN, "--loss", "sigma", "--backbone", "compact", "--iterations", 12,
                 "--batch", 4, "--resize", 64, "--crop", 48, "--workers", 1, "--threads", 2, "--log-every", 4, "--quiet")
    EVAL = os.path.join(TMP.path, "eval")
    fixtures.run("eval", "--data", DATA, "--run", RUN, "--out", EVAL, "--quiet")


def tearDownModule():
    TMP.close()


def per_image(eval_dir):
    with open(os.path.join(eval_dir, "per_image.csv"), newline="") as f:
        return {row["image"]: row for row in csv.DictReader(f)}


def poses(rows):
    return {name: [float(row[k]) for k in ["pred_x", "pred_y", "pred_z", "pred_qw", "pred_qx", "pred_qy", "pred_qz"]]
            for name, row in rows.items()}


class RunsTest(unittest.TestCase):
    def python_predictions(self, model):
        """{image: [x, y, z, qw, qx, qy, qz]} in the dataset's frame, from geomloss.Dataset."""
        data = geomloss.Dataset(DATA, "test", resize=64, crop=48, points=False)
        out = {}
        with torch.no_grad():
            for item in data:
                x, q = model(item["image"][None])
                q = -q[0] if q[0, 0] < 0 else q[0]
                out[item["name"]] = (x[0].double() + data.frame_offset).tolist() + q.double().tolist()
        return out

    def assert_poses_close(self, got, expected, tolerance=2e-5):
        self.assertEqual(sorted(got), sorted(expected))
        for name in expected:
            for a, b in zip(got[name], expected[name]):
                self.assertAlmostEqual(a, b, delta=tolerance * max(1.0, abs(b)), msg=name)

    def test_export_and_load_run_predict_what_eval_reports(self):
        script = os.path.join(TMP.path, "model.pt")
        fixtures.run("export", "--run", RUN, "--out", script)
        network = torch.jit.load(script)
        self.assertEqual((network.resize, network.crop), (64, 48))
        self.assertEqual(json.loads(network.settings_json)["loss"], "sigma")
        expected = poses(per_image(EVAL))
        self.assert_poses_close(self.python_predictions(network), expected)

        model = geomloss.load_run(RUN)
        self.assertIsInstance(model, torch.nn.Module)
        self.assertEqual((model.settings["backbone"], model.crop, model.resize), ("compact", 48, 64))
        self.assertNotEqual(model.s_q, -3.0)  # learned
        self.assert_poses_close(self.python_predictions(model), expected)
        with self.assertRaisesRegex(RuntimeError, "no_such_run"):
            geomloss.load_run(os.path.join(TMP.path, "no_such_run"))

    def test_predict_then_eval_predictions(self):
        photos = os.path.join(TMP.path, "photos")
        test_names = list(per_image(EVAL))
        for name in test_names:
            os.makedirs(os.path.dirname(os.path.join(photos, name)), exist_ok=True)
            shutil.copy(os.path.join(DATA, "images", name), os.path.join(photos, name))
        as_csv, as_txt = os.path.join(TMP.path, "poses.csv"), os.path.join(TMP.path, "images.txt")
        fixtures.run("predict", "--run", RUN, "--images", photos, "--out", as_csv, "--out", as_txt, "--quiet")
        expected = poses(per_image(EVAL))
        with open(as_csv, newline="") as f:
            rows = {r["image"]: [float(r[k]) for k in ["x", "y", "z", "qw", "qx", "qy", "qz"]] for r in csv.DictReader(f)}
        self.assert_poses_close(rows, expected, tolerance=1e-7)
        reference = per_image(EVAL)
        for source in [as_csv, as_txt]:
            out = os.path.join(TMP.path, "eval_of_" + os.path.basename(source))
            fixtures.run("eval", "--data", DATA, "--predictions", source, "--method", "sigma", "--out", out)
            got = per_image(out)
            self.assertEqual(list(got), list(reference))
            for name, row in got.items():
                for key in ["position_error_m", "rotation_error_deg", "label_x", "label_qw"]:
                    self.assertAlmostEqual(float(row[key]), float(reference[name][key]), delta=1e-5, msg=(source, key))
                # The same poses (to the file's digits) have the same reprojection error.
                a, b = float(row["reprojection_median_px"]), float(reference[name]["reprojection_median_px"])
                self.assertTrue(a == b or abs(a - b) <= 1e-3 * (1 + abs(b)), msg=(source, name, a, b))
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            with open(os.path.join(EVAL, "summary.json")) as f:
                run_summary = json.load(f)
            self.assertEqual((summary["method"], summary["failed"]), ("sigma", 0))
            # Imported poses carry the dataset's fingerprint, as a run's evaluation does.
            self.assertEqual(summary["dataset_fingerprint"], run_summary["dataset_fingerprint"])
            self.assertTrue(summary["method_label"].startswith("sigma ("))

    def test_eval_predictions_written_by_python(self):
        names = list(per_image(EVAL))
        predictions = self.python_predictions(geomloss.load_run(RUN))
        path = os.path.join(TMP.path, "python_poses.csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["image", "x", "y", "z", "qw", "qx", "qy", "qz"])
            w.writerow([names[0]] + predictions[names[0]])
            w.writerow([names[1]] + [""] * 7)  # no pose for this one; names[2:] left out
        out = os.path.join(TMP.path, "eval_python")
        r = fixtures.run("eval", "--data", DATA, "--predictions", path, "--method", "sigma+reprojection", "--label",
                         "mine", "--out", out)
        self.assertIn(f"{len(names) - 2} images of the split have no line", r.stdout)
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual((summary["count"], summary["failed"], summary["method_label"]), (len(names), len(names) - 1, "mine"))
        got = per_image(out)
        self.assertAlmostEqual(float(got[names[0]]["position_error_m"]),
                               float(per_image(EVAL)[names[0]]["position_error_m"]), delta=1e-5)
        self.assertEqual(got[names[1]]["position_error_m"], "inf")

        report = os.path.join(TMP.path, "report")
        fixtures.run("tables", "--out", report, EVAL, out, "--quiet")
        with open(os.path.join(report, "scenes.md")) as f:
            self.assertIn("σ then reprojection", f.read())

        with open(path, "a") as f:
            f.write("not_in_the_split.png,1,2,3,1,0,0,0\n")
        # The folder holds the evaluation above: replacing it takes --overwrite (refused otherwise).
        r = fixtures.run("eval", "--data", DATA, "--predictions", path, "--method", "sigma", "--out", out, check=False)
        self.assertIn("already holds an evaluation", r.stderr)
        self.assertIn("pass --overwrite", r.stderr)
        r = fixtures.run("eval", "--data", DATA, "--predictions", path, "--method", "sigma", "--out", out,
                         "--overwrite", check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("python_poses.csv: line 4: image 'not_in_the_split.png' is not in the test split", r.stderr)
        r = fixtures.run("eval", "--data", DATA, "--predictions", path, "--out", out, check=False)
        self.assertIn("--predictions needs --method", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
