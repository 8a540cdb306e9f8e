#!/usr/bin/env python3
"""Python side of the geomloss LibTorch ops.

Usage: test_ops_gradcheck.py /path/to/libgeomloss_torch.so

Loads the shared library with torch.ops.load_library (the TORCH_LIBRARY registrations, not
the C++ wrappers), runs torch.autograd.gradcheck on every op in float64, and compares the
reprojection op with a small pure-PyTorch implementation written here. Exits 77 (ctest's
SKIP_RETURN_CODE) when torch cannot be imported.
"""
import math
import sys
import unittest

try:
    import torch
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"SKIPPED: python3-torch is not installed for {sys.executable} ({error})")
    sys.exit(77)

LIBRARY = None


def ops():
    return torch.ops.geomloss


def random_poses(batch, generator, noise=0.1):
    x_label = 10 * torch.rand(batch, 3, generator=generator, dtype=torch.float64) - 5
    q_label = torch.randn(batch, 4, generator=generator, dtype=torch.float64)
    q_label = q_label / q_label.norm(dim=1, keepdim=True)
    x_pred = x_label + noise * torch.randn(batch, 3, generator=generator, dtype=torch.float64)
    q_pred = 1.7 * (q_label + 0.3 * noise * torch.randn(batch, 4, generator=generator,
                                                        dtype=torch.float64))
    return x_pred, q_pred, x_label, q_label


def rotation(q):
    """[B, 3, 3] world-to-camera rotations of quaternions (w, x, y, z), normalised."""
    q = q / q.norm(dim=-1, keepdim=True)
    w, x, y, z = q.unbind(-1)
    return torch.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1).reshape(-1, 3, 3)


def random_scene(counts, generator):
    """Points drawn in each label camera: pixels over [-40, size + 40], some behind."""
    x_pred, q_pred, x_label, q_label = random_poses(len(counts), generator, noise=0.05)
    points, intrinsics, bounds = [], [], []
    for b, n in enumerate(counts):
        fx, fy = 180 + 40 * torch.rand(2, generator=generator, dtype=torch.float64)
        width, height = (240.0, 200.0) if b % 2 else (224.0, 224.0)
        cx, cy = width / 2, height / 2
        intrinsics.append([fx.item(), fy.item(), cx, cy])
        bounds.append([0.0, width, 0.0, height])
        u = -40 + (width + 80) * torch.rand(n, generator=generator, dtype=torch.float64)
        v = -40 + (height + 80) * torch.rand(n, generator=generator, dtype=torch.float64)
        z = 1 + 19 * torch.rand(n, generator=generator, dtype=torch.float64)
        z = torch.where(torch.rand(n, generator=generator, dtype=torch.float64) < 0.1, -z / 4, z)
        p_cam = torch.stack([(u - cx) / fx * z, (v - cy) / fy * z, z], -1)
        points.append(p_cam @ rotation(q_label[b:b + 1])[0] + x_label[b])  # R^T p + c
    offsets = torch.tensor([0] + list(counts), dtype=torch.int64).cumsum(0)
    return (x_pred, q_pred, x_label, q_label, torch.cat(points) if points else
            torch.zeros(0, 3, dtype=torch.float64), offsets,
            torch.tensor(intrinsics, dtype=torch.float64),
            torch.tensor(bounds, dtype=torch.float64))


def python_reprojection_loss(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                             image_bounds, norm="l1", margin=0.0, min_depth=1e-6):
    """A per-image loop: the third implementation (after the op and tensor_reference)."""
    losses, counts = [], []
    for b in range(x_pred.shape[0]):
        g = points[offsets[b]:offsets[b + 1]]
        fx, fy, cx, cy = intrinsics[b]
        u_min, u_max, v_min, v_max = image_bounds[b]

        def pixels(x, q):
            p = (g - x) @ rotation(q[None])[0].T
            z = p[:, 2]
            safe_z = torch.where(z > min_depth, z, torch.ones_like(z))
            return torch.stack([fx * p[:, 0] / safe_z + cx, fy * p[:, 1] / safe_z + cy], -1), z

        uv_pred, z_pred = pixels(x_pred[b], q_pred[b])
        uv_label, z_label = pixels(x_label[b], q_label[b])
        u, v = uv_pred.detach().unbind(-1)
        used = (z_pred > min_depth) & (z_label > min_depth)
        used &= (u >= u_min - margin) & (u <= u_max + margin) & (v >= v_min - margin) & (v <= v_max + margin)
        r = (uv_pred - uv_label)[used]
        if norm == "l1":
            per_point = r.abs().sum(-1)
        elif norm == "l2sq":
            per_point = (r * r).sum(-1)
        else:
            raise ValueError(norm)
        count = int(used.sum())
        losses.append(per_point.sum() / count if count else per_point.sum() * 0)
        counts.append(count)
    return torch.stack(losses), torch.tensor(counts, dtype=torch.int64)


class GradcheckTest(unittest.TestCase):
    def setUp(self):
        self.generator = torch.Generator().manual_seed(7)

    def gradcheck(self, fn, inputs):
        self.assertTrue(torch.autograd.gradcheck(fn, inputs, eps=1e-6, atol=1e-6, rtol=1e-5))

    def test_position_loss(self):
        x_pred, _, x_label, _ = random_poses(5, self.generator)
        for norm in ["l1", "l2", "l2sq", "huber:0.1", "tukey:0.3"]:
            self.gradcheck(lambda x: ops().position_loss(x, x_label, norm),
                           (x_pred.requires_grad_(),))

    def test_orientation_loss(self):
        _, q_pred, _, q_label = random_poses(5, self.generator)
        for norm in ["l1", "l2", "l2sq", "huber:0.1", "tukey:0.3"]:
            self.gradcheck(lambda q: ops().orientation_loss(q, q_label, norm),
                           (q_pred.requires_grad_(),))

    def test_beta_loss(self):
        x_pred, q_pred, x_label, q_label = random_poses(5, self.generator)
        self.gradcheck(lambda x, q: ops().beta_loss(x, q, x_label, q_label, 500.0, "l1"),
                       (x_pred.requires_grad_(), q_pred.requires_grad_()))
        # Schema defaults: beta = 500, norm = l1.
        torch.testing.assert_close(ops().beta_loss(x_pred, q_pred, x_label, q_label),
                                   ops().beta_loss(x_pred, q_pred, x_label, q_label, 500.0, "l1"))

    def test_homoscedastic_loss(self):
        x_pred, q_pred, x_label, q_label = random_poses(5, self.generator)
        s_x = torch.tensor(0.0, dtype=torch.float64, requires_grad=True)
        s_q = torch.tensor([-3.0], dtype=torch.float64, requires_grad=True)
        self.gradcheck(
            lambda x, q, sx, sq: ops().homoscedastic_loss(x, q, x_label, q_label, sx, sq, "l2"),
            (x_pred.requires_grad_(), q_pred.requires_grad_(), s_x, s_q))

    def test_quaternion_angle_error(self):
        _, q1, _, q2 = random_poses(6, self.generator, noise=0.5)
        self.gradcheck(ops().quaternion_angle_error,
                       (q1.requires_grad_(), q2.requires_grad_()))
        a = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
        b = torch.tensor([[math.cos(0.5), math.sin(0.5), 0.0, 0.0]], dtype=torch.float64)
        self.assertAlmostEqual(ops().quaternion_angle_error(a, -b).item(), math.degrees(1.0),
                               places=10)

    def test_reprojection_loss(self):
        scene = random_scene([30, 0, 25, 40], self.generator)
        x_pred, q_pred = scene[0].requires_grad_(), scene[1].requires_grad_()
        for norm, margin in [("l1", 0.0), ("l2", 10.0), ("l2sq", 0.0), ("huber:5", 0.0),
                             ("tukey:20", 5.0)]:
            self.gradcheck(
                lambda x, q: ops().reprojection_loss(x, q, *scene[2:], norm, margin)[0],
                (x_pred, q_pred))

    def test_reprojection_matches_pure_pytorch(self):
        scene = random_scene([50, 0, 35, 60, 20], self.generator)
        for norm, margin in [("l1", 0.0), ("l2sq", 12.0)]:
            x_pred = scene[0].clone().requires_grad_()
            q_pred = scene[1].clone().requires_grad_()
            loss, count = ops().reprojection_loss(x_pred, q_pred, *scene[2:], norm=norm,
                                                  margin=margin)
            self.assertEqual(count.dtype, torch.int64)
            gx, gq = torch.autograd.grad((loss * torch.arange(1.0, 6.0, dtype=torch.float64))
                                         .sum(), (x_pred, q_pred))
            x_ref = scene[0].clone().requires_grad_()
            q_ref = scene[1].clone().requires_grad_()
            ref_loss, ref_count = python_reprojection_loss(x_ref, q_ref, *scene[2:], norm=norm,
                                                           margin=margin)
            rx, rq = torch.autograd.grad((ref_loss * torch.arange(1.0, 6.0, dtype=torch.float64))
                                         .sum(), (x_ref, q_ref))
            torch.testing.assert_close(count, ref_count)
            self.assertEqual(count[1].item(), 0)
            self.assertEqual(loss[1].item(), 0.0)
            torch.testing.assert_close(loss, ref_loss.detach(), rtol=1e-9, atol=1e-9)
            torch.testing.assert_close(gx, rx, rtol=1e-9, atol=1e-9)
            torch.testing.assert_close(gq, rq, rtol=1e-9, atol=1e-9)

    def test_float32_and_labels_without_gradient(self):
        scene = random_scene([40, 30], self.generator)
        scene32 = [t.float() if t.is_floating_point() else t for t in scene]
        x_pred = scene32[0].requires_grad_()
        x_label = scene32[2].requires_grad_()
        loss, _ = ops().reprojection_loss(x_pred, scene32[1], x_label, *scene32[3:])
        self.assertEqual(loss.dtype, torch.float32)
        gx, gl = torch.autograd.grad(loss.sum(), (x_pred, x_label), allow_unused=True)
        self.assertEqual(gx.dtype, torch.float32)
        self.assertIsNone(gl)

    def test_error_message_names_argument(self):
        scene = list(random_scene([5, 6], self.generator))
        scene[4] = scene[4].clone()
        scene[4][3, 1] = float("nan")
        with self.assertRaisesRegex(RuntimeError, "reprojection_loss: points contains NaN or Inf"):
            ops().reprojection_loss(*scene)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    LIBRARY = sys.argv.pop(1)
    torch.ops.load_library(LIBRARY)
    unittest.main(verbosity=2)
