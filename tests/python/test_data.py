#!/usr/bin/env python3
"""geomloss.Dataset and geomloss.read_model: the C++ readers and the trainer's data pipeline
from Python.

- Dataset items collated equal the C++ BatchLoader's training batches bit for bit (same images,
  crops, labels, points, intrinsics), and a DataLoader with worker processes works;
- a centre crop without resizing is the photo's pixels as PIL decodes them, p / 127.5 - 1;
- labels are the model's poses (centre - frame_offset, w >= 0), and the visible points are
  points the image observes, both checked with a reader of COLMAP's binary files written here;
- read_model agrees with that reader, reads NVM and Bundler, and bad files raise geomloss.FormatError with
  the C++ message (file and byte offset or line).
Needs GEOMLOSS_BIN_DIR (to synthesise the dataset); exits 77 without torch.
"""
import json
import os
import struct
import sys
import unittest

try:
    import numpy as np
    import torch
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"SKIPPED: python3-torch is not installed for {sys.executable} ({error})")
    sys.exit(77)

import geomloss
import fixtures

TMP = None
DATA = None


def setUpModule():
    global TMP, DATA
    TMP = fixtures.TempDir("geomloss_py_data_")
    DATA = fixtures.synthetic_street(os.path.join(TMP.path, "street"))


def tearDownModule():
    TMP.close()


class BinaryModel:
    """COLMAP's cameras.bin / images.bin / points3D.bin (little endian), read with struct."""

    def __init__(self, folder):
        self.cameras, self.images, self.points = {}, {}, {}
        params_of = {0: 3, 1: 4, 2: 4, 3: 5, 4: 8}
        with open(os.path.join(folder, "cameras.bin"), "rb") as f:
            for _ in range(self.u64(f)):
                cid, model, w, h = struct.unpack("<iiQQ", f.read(24))
                self.cameras[cid] = (model, w, h, struct.unpack(f"<{params_of[model]}d", f.read(8 * params_of[model])))
        with open(os.path.join(folder, "images.bin"), "rb") as f:
            for _ in range(self.u64(f)):
                iid, qw, qx, qy, qz, tx, ty, tz, cid = struct.unpack("<I7dI", f.read(64))
                name = b""
                while (c := f.read(1)) != b"\0":
                    name += c
                n = self.u64(f)
                obs = [struct.unpack("<ddQ", f.read(24)) for _ in range(n)]
                self.images[iid] = (name.decode(), (qw, qx, qy, qz), (tx, ty, tz), cid, obs)
        with open(os.path.join(folder, "points3D.bin"), "rb") as f:
            for _ in range(self.u64(f)):
                pid, x, y, z, r, g, b, err = struct.unpack("<Q3d3Bd", f.read(43))
                track = [struct.unpack("<II", f.read(8)) for _ in range(self.u64(f))]
                self.points[pid] = ((x, y, z), (r, g, b), err, track)

    @staticmethod
    def u64(f):
        return struct.unpack("<Q", f.read(8))[0]


def rotation(q):
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class DatasetTest(unittest.TestCase):
    def test_items_collated_equal_the_trainer_batches(self):
        data = geomloss.Dataset(DATA, "train", resize=64, crop=48, points_per_image=100, seed=3)
        loader = geomloss._geomloss._TrainerLoader(DATA, batch=4, resize=64, crop=48, seed=3, with_points=True,
                                                   points_per_image=100)
        corners = set()
        for iteration in range(5):
            expected = loader.get(iteration)
            items = [data.item(i, *crop) for i, crop in zip(expected["indices"], expected["crops"])]
            batch = geomloss.collate(items)
            corners.update(map(tuple, expected["crops"]))
            for key in ["images", "x", "q", "points", "offsets", "intrinsics", "image_bounds"]:
                self.assertTrue(torch.equal(batch[key], torch.from_numpy(expected[key])), key)
            self.assertEqual(batch["images"].shape, (4, 3, 48, 48))
            self.assertEqual(batch["offsets"].dtype, torch.int64)
        self.assertGreater(len(corners), 5)  # random crops, not one corner

    def test_random_crops_and_a_dataloader_with_worker_processes(self):
        data = geomloss.Dataset(DATA, "train", resize=64, crop=48, points_per_image=50)
        self.assertTrue(data.random_crop)
        torch.manual_seed(5)
        loader = torch.utils.data.DataLoader(data, batch_size=3, shuffle=True, num_workers=2,
                                             collate_fn=geomloss.collate, drop_last=True)
        seen = 0
        for batch in loader:
            for k, (i, (x0, y0)) in enumerate(zip(batch["indices"], batch["crops"])):
                self.assertTrue(0 <= x0 <= 85 - 48 and 0 <= y0 <= 64 - 48, (x0, y0))  # 96 x 72 resized to 85 x 64
                again = data.item(i, x0, y0)
                self.assertTrue(torch.equal(batch["images"][k], again["image"]))
            seen += len(batch["indices"])
        self.assertEqual(seen, 12)

    def test_centre_crop_without_resize_is_the_photo(self):
        from PIL import Image
        data = geomloss.Dataset(DATA, "test", resize=72, crop=48, points=False)
        self.assertFalse(data.random_crop)
        item = data[1]
        self.assertEqual(item["crop"], (24, 12))
        self.assertNotIn("points", item)
        rgb = np.asarray(Image.open(os.path.join(data.images_dir, item["name"])).convert("RGB"))
        crop = rgb[12:60, 24:72].astype(np.float32) * np.float32(1 / 127.5) - np.float32(1)
        self.assertTrue(torch.equal(item["image"], torch.from_numpy(crop.transpose(2, 0, 1).copy())))

    def test_labels_and_points_are_the_model_s(self):
        model = BinaryModel(os.path.join(DATA, "model"))
        with open(os.path.join(DATA, "metadata.json")) as f:
            offset = np.array(json.load(f)["frame_offset"])
        data = geomloss.Dataset(DATA, "train", resize=64, crop=48, points_per_image=0)
        np.testing.assert_array_equal(data.frame_offset.numpy(), offset)
        by_name = {image[0]: image for image in model.images.values()}
        for index in range(len(data)):
            item = data[index]
            name, q, t, cid, observations = by_name[item["name"]]
            centre = -rotation(q).T @ np.array(t)
            q = np.array(q) / np.linalg.norm(q)
            q = -q if q[0] < 0 else q
            np.testing.assert_allclose(item["x"].numpy(), (centre - offset).astype(np.float32), rtol=0, atol=1e-5)
            np.testing.assert_allclose(item["q"].numpy(), q.astype(np.float32), rtol=0, atol=1e-6)
            # Every point the image observes, each once (points_per_image=0 keeps all).
            observed = {pid for _, _, pid in observations if pid != 2 ** 64 - 1}
            expected = sorted(tuple(np.float32(np.array(model.points[pid][0]) - offset)) for pid in observed)
            got = sorted(tuple(p) for p in item["points"].numpy())
            self.assertEqual(got, expected)
            fx, fy, cx, cy = model.cameras[cid][3]
            scale = 64 / 72
            self.assertAlmostEqual(item["intrinsics"][0].item(), fx * round(96 * scale) / 96, places=3)
        with self.assertRaises(IndexError):
            data[len(data)]

    def test_read_model_equals_the_binary_files(self):
        model = BinaryModel(os.path.join(DATA, "model"))
        m = geomloss.read_model(os.path.join(DATA, "model"))
        self.assertEqual(m["format"], "colmap")
        self.assertEqual(m["images"]["id"].tolist(), sorted(model.images))
        for k, iid in enumerate(m["images"]["id"]):
            name, q, t, cid, obs = model.images[iid]
            self.assertEqual(m["images"]["name"][k], name)
            self.assertEqual(m["images"]["q"][k].tolist(), list(q))
            self.assertEqual(m["images"]["t"][k].tolist(), list(t))
            self.assertEqual(m["images"]["camera_id"][k], cid)
            np.testing.assert_allclose(m["images"]["centre"][k], -rotation(q).T @ np.array(t), atol=1e-9)
            self.assertEqual(m["images"]["points2D"][k].tolist(), [[x, y] for x, y, _ in obs])
            self.assertEqual(m["images"]["point3D_id"][k].tolist(), [-1 if p == 2 ** 64 - 1 else p for _, _, p in obs])
        self.assertEqual(m["points3D"]["id"].tolist(), sorted(model.points))
        for k, pid in enumerate(m["points3D"]["id"]):
            xyz, rgb, err, track = model.points[pid]
            self.assertEqual(m["points3D"]["xyz"][k].tolist(), list(xyz))
            self.assertEqual(m["points3D"]["rgb"][k].tolist(), list(rgb))
            self.assertEqual(m["points3D"]["error"][k], err)
            self.assertEqual(m["points3D"]["track_length"][k], len(track))
        for k, cid in enumerate(m["cameras"]["id"]):
            model_id, w, h, params = model.cameras[cid]
            self.assertEqual((m["cameras"]["width"][k], m["cameras"]["height"][k]), (w, h))
            self.assertEqual(m["cameras"]["params"][k].tolist(), list(params))
            self.assertEqual(m["cameras"]["model"][k], {0: "SIMPLE_PINHOLE", 1: "PINHOLE"}.get(model_id, "?"))

    def test_read_model_nvm(self):
        path = os.path.join(TMP.path, "two.nvm")
        with open(path, "w") as f:
            f.write("NVM_V3\n\n2\na.jpg 500 1 0 0 0 1 2 3 0 0\nb.jpg 600 0.5 0.5 0.5 0.5 -1 0 4 0 0\n"
                    "1\n0.5 0.25 9 200 100 50 2 0 7 1.5 -2 1 8 3 4\n")
        m = geomloss.read_model(path)
        self.assertEqual(m["format"], "nvm")
        self.assertEqual(m["images"]["name"], ["a.jpg", "b.jpg"])
        np.testing.assert_allclose(m["images"]["centre"], [[1, 2, 3], [-1, 0, 4]], atol=1e-12)
        self.assertEqual(m["images"]["q"][1].tolist(), [0.5, 0.5, 0.5, 0.5])
        self.assertEqual(m["points3D"]["xyz"].tolist(), [[0.5, 0.25, 9.0]])
        self.assertEqual(m["points3D"]["rgb"].tolist(), [[200, 100, 50]])
        self.assertEqual(m["images"]["points2D"][0].tolist(), [[1.5, -2.0]])
        self.assertEqual(m["cameras"]["params"][1][0], 600)

    def test_read_model_bundler(self):
        folder = os.path.join(TMP.path, "bundler")
        os.makedirs(folder)
        with open(os.path.join(folder, "bundle.out"), "w") as f:
            # Camera 0: R = I, t = (1, 2, 3); camera 1 unregistered; one point seen by camera 0.
            f.write("# Bundle file v0.3\n2 1\n400 0 0\n1 0 0\n0 1 0\n0 0 1\n1 2 3\n"
                    + "0 0 0\n" * 5 + "0.5 -1 2\n10 20 30\n1 0 5 3.5 -4\n")
        with open(os.path.join(folder, "list.txt"), "w") as f:
            f.write("first.jpg 0 400\nsecond.jpg\n")
        m = geomloss.read_model(os.path.join(folder, "bundle.out"))
        self.assertEqual((m["format"], m["unregistered"], m["images"]["name"]), ("bundler", 1, ["first.jpg"]))
        # COLMAP's frame: rows 2 and 3 of R and t negated; the centre -R^T t is the same.
        np.testing.assert_allclose(m["images"]["t"][0], [1, -2, -3])
        np.testing.assert_allclose(m["images"]["centre"][0], [-1, -2, -3], atol=1e-12)
        np.testing.assert_allclose(np.abs(m["images"]["q"][0]), [0, 1, 0, 0], atol=1e-12)
        self.assertEqual(m["points3D"]["xyz"].tolist(), [[0.5, -1.0, 2.0]])
        self.assertEqual(m["images"]["points2D"][0].tolist(), [[3.5, 4.0]])  # y down, principal point 0
        self.assertEqual(m["cameras"]["model"], ["RADIAL"])

    def test_errors_are_python_exceptions_with_the_cpp_message(self):
        broken = os.path.join(TMP.path, "broken_model")
        os.makedirs(broken)
        for name in ["cameras.bin", "images.bin", "points3D.bin"]:
            with open(os.path.join(DATA, "model", name), "rb") as src, open(os.path.join(broken, name), "wb") as dst:
                data = src.read()
                dst.write(data[:len(data) // 2] if name == "images.bin" else data)
        with self.assertRaisesRegex(geomloss.FormatError, r"images\.bin: byte offset \d+"):
            geomloss.read_model(broken)
        self.assertTrue(issubclass(geomloss.FormatError, ValueError))
        with self.assertRaisesRegex(geomloss.FormatError, "nowhere"):
            geomloss.read_model(os.path.join(TMP.path, "nowhere"))
        listed = os.path.join(TMP.path, "listed")
        fixtures.run("synth", "--preset", "room", "--out", listed, "--train", 3, "--test", 2, "--width", 32,
                     "--height", 24, "--points", 200, "--quiet")
        with open(os.path.join(listed, "train.txt"), "a") as f:
            f.write("not_an_image.png\n")
        with self.assertRaisesRegex(geomloss.FormatError, r"train\.txt: line 4: .*not_an_image\.png"):
            geomloss.Dataset(listed, "train", resize=24, crop=24)
        with self.assertRaisesRegex(ValueError, "resize"):
            geomloss.Dataset(DATA, "train", resize=32, crop=48)


if __name__ == "__main__":
    unittest.main(verbosity=2)
