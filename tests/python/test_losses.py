#!/usr/bin/env python3
"""The Python package's losses (geomloss.ops and geomloss.nn) against plain PyTorch written here,
values and gradients, and torch.autograd.gradcheck of each in float64.

Run with PYTHONPATH pointing at a built or installed package (ctest sets BUILD/python); exits 77
(ctest's SKIP_RETURN_CODE) when torch cannot be imported.
"""
import math
import os
import sys
import unittest

try:
    import torch
except ImportError as error:  # pragma: no cover - depends on the machine
    print(f"SKIPPED: python3-torch is not installed for {sys.executable} ({error})")
    sys.exit(77)

import geomloss

# Random poses and scenes, and the per-image loop of the reprojection op, shared with the
# operators' own Python test.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "libgeomloss", "torch"))
import test_ops_gradcheck as reference  # noqa: E402

NORMS = ["l1", "l2", "l2sq", "huber:0.1", "tukey:0.3"]


def plain_norm(r, norm):
    """||r||_g over the last axis, as docs/losses.md defines the norms."""
    squared = (r * r).sum(-1)
    name, _, parameter = norm.partition(":")
    if name == "l1":
        return r.abs().sum(-1)
    if name == "l2":
        return squared.sqrt()
    if name == "l2sq":
        return squared
    if name == "huber":
        delta = float(parameter or 1.0)
        return torch.where(squared <= delta * delta, 0.5 * squared, delta * (squared.sqrt() - 0.5 * delta))
    if name == "tukey":
        c2 = float(parameter or 4.685) ** 2
        u = 1 - squared / c2
        return torch.where(squared >= c2, torch.full_like(squared, c2 / 6), c2 / 6 * (1 - u ** 3))
    raise ValueError(norm)


def plain_position(x_pred, x_label, norm):
    return plain_norm(x_label - x_pred, norm)


def plain_orientation(q_pred, q_label, norm):
    label = q_label / q_label.norm(dim=1, keepdim=True)
    label = torch.where(label[:, :1] < 0, -label, label)
    return plain_norm(label - q_pred / q_pred.norm(dim=1, keepdim=True), norm)


def plain_angle_deg(q1, q2):
    """2 atan2(|vec(conj(q1) q2)|, |w(conj(q1) q2)|) in degrees."""
    w1, v1 = q1[:, 0], -q1[:, 1:]
    w2, v2 = q2[:, 0], q2[:, 1:]
    w = w1 * w2 - (v1 * v2).sum(1)
    v = w1[:, None] * v2 + w2[:, None] * v1 + torch.cross(v1, v2, dim=1)
    return torch.rad2deg(2 * torch.atan2(v.norm(dim=1), w.abs()))


def plain_reprojection(x_pred, q_pred, x_label, q_label, points, intrinsics, bounds, norm, margin):
    """Per-image loop over lists of points: pixels K R(q) (g - x), used where both depths exceed
    1e-6 and the predicted pixel lies in [u_min - margin, u_max + margin] x [v_min - margin,
    v_max + margin]; the mean residual norm over the used points (0 when none)."""
    losses, counts = [], []
    for b, g in enumerate(points):
        fx, fy, cx, cy = intrinsics[b]
        u_min, u_max, v_min, v_max = bounds[b]
        uv, depth = [], []
        for x, q in ((x_pred[b], q_pred[b]), (x_label[b], q_label[b])):
            p = (reference.rotation(q[None])[0] @ (g - x).T).T
            z = torch.where(p[:, 2] > 1e-6, p[:, 2], torch.ones_like(p[:, 2]))
            uv.append(torch.stack([fx * p[:, 0] / z + cx, fy * p[:, 1] / z + cy], 1))
            depth.append(p[:, 2])
        u, v = uv[0].detach().unbind(1)
        used = (depth[0] > 1e-6) & (depth[1] > 1e-6)
        used &= (u >= u_min - margin) & (u <= u_max + margin) & (v >= v_min - margin) & (v <= v_max + margin)
        per_point = plain_norm((uv[0] - uv[1])[used], norm)
        counts.append(int(used.sum()))
        losses.append(per_point.sum() / counts[-1] if counts[-1] else per_point.sum() * 0)
    return torch.stack(losses), torch.tensor(counts)


class LossTest(unittest.TestCase):
    def setUp(self):
        self.generator = torch.Generator().manual_seed(11)
        self.poses = reference.random_poses(6, self.generator)

    def gradcheck(self, fn, inputs):
        self.assertTrue(torch.autograd.gradcheck(fn, inputs, eps=1e-6, atol=1e-6, rtol=1e-5))

    def assert_same(self, fn, plain, inputs):
        """fn and plain give the same values and the same gradients of a weighted sum."""
        a = [t.clone().requires_grad_() for t in inputs]
        b = [t.clone().requires_grad_() for t in inputs]
        value, expected = fn(*a), plain(*b)
        torch.testing.assert_close(value, expected, rtol=1e-10, atol=1e-12)
        weights = torch.linspace(0.5, 2.0, value.numel(), dtype=value.dtype).reshape(value.shape)
        for ga, gb in zip(torch.autograd.grad((value * weights).sum(), a),
                          torch.autograd.grad((expected * weights).sum(), b)):
            torch.testing.assert_close(ga, gb, rtol=1e-9, atol=1e-10)

    def test_position_and_orientation_losses(self):
        x_pred, q_pred, x_label, q_label = self.poses
        for norm in NORMS:
            self.assert_same(lambda x: geomloss.position_loss(x, x_label, norm),
                             lambda x: plain_position(x, x_label, norm), [x_pred])
            self.assert_same(lambda q: geomloss.orientation_loss(q, q_label, norm),
                             lambda q: plain_orientation(q, q_label, norm), [q_pred])
            self.gradcheck(lambda q: geomloss.orientation_loss(q, q_label, norm), (q_pred.clone().requires_grad_(),))
        # The label's sign does not matter (w >= 0 hemisphere).
        torch.testing.assert_close(geomloss.orientation_loss(q_pred, -q_label),
                                   geomloss.orientation_loss(q_pred, q_label))

    def test_beta_loss_and_module(self):
        x_pred, q_pred, x_label, q_label = self.poses
        plain = lambda x, q: plain_position(x, x_label, "l2") + 250 * plain_orientation(q, q_label, "l2")  # noqa: E731
        self.assert_same(lambda x, q: geomloss.beta_loss(x, q, x_label, q_label, 250, "l2"), plain, [x_pred, q_pred])
        module = geomloss.BetaLoss(beta=250, norm="l2")
        self.assert_same(lambda x, q: module(x, q, x_label, q_label), lambda x, q: plain(x, q).mean(), [x_pred, q_pred])
        self.gradcheck(lambda x, q: module(x, q, x_label, q_label),
                       (x_pred.clone().requires_grad_(), q_pred.clone().requires_grad_()))
        self.assertEqual(geomloss.BetaLoss().beta, 500.0)

    def test_homoscedastic_loss_and_module(self):
        x_pred, q_pred, x_label, q_label = self.poses
        module = geomloss.HomoscedasticLoss(norm="l1")
        self.assertEqual([(n, p.item()) for n, p in module.named_parameters()], [("s_x", 0.0), ("s_q", -3.0)])

        def plain(x, q, s_x, s_q):
            return (plain_position(x, x_label, "l1") * torch.exp(-s_x) + s_x
                    + plain_orientation(q, q_label, "l1") * torch.exp(-s_q) + s_q).mean()

        s = [torch.tensor(0.4, dtype=torch.float64), torch.tensor(-2.5, dtype=torch.float64)]
        self.assert_same(lambda x, q, sx, sq: geomloss.homoscedastic_loss(x, q, x_label, q_label, sx, sq).mean(),
                         plain, [x_pred, q_pred] + s)
        # The module's own parameters (float32) get the gradient of the float64 loss.
        with torch.no_grad():
            module.s_x.fill_(0.4)
            module.s_q.fill_(-2.5)
        x = x_pred.clone().requires_grad_()
        loss = module(x, q_pred, x_label, q_label)
        loss.backward()
        sx, sq = (t.clone().requires_grad_() for t in s)
        plain(x_pred, q_pred, sx, sq).backward()
        self.assertAlmostEqual(loss.item(), plain(x_pred, q_pred, *s).item(), places=6)
        self.assertAlmostEqual(module.s_x.grad.item(), sx.grad.item(), places=6)
        self.assertAlmostEqual(module.s_q.grad.item(), sq.grad.item(), places=6)
        self.gradcheck(lambda x, q, a, b: geomloss.homoscedastic_loss(x, q, x_label, q_label, a, b, "huber:0.2"),
                       tuple(t.clone().requires_grad_() for t in [x_pred, q_pred] + s))

    def test_quaternion_angle_error(self):
        _, q1, _, q2 = reference.random_poses(6, self.generator, noise=0.5)
        self.assert_same(geomloss.quaternion_angle_error, plain_angle_deg, [q1, q2])
        a = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
        b = torch.tensor([[math.cos(0.25), 0.0, math.sin(0.25), 0.0]], dtype=torch.float64)
        self.assertAlmostEqual(geomloss.quaternion_angle_error(a, -3 * b).item(), math.degrees(0.5), places=10)

    def scene(self, counts):
        x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, bounds = reference.random_scene(counts, self.generator)
        sizes = bounds[:, [1, 3]]  # the scenes' bounds are [0, w, 0, h] in pixels
        per_image = [points[offsets[b]:offsets[b + 1]] for b in range(len(counts))]
        return x_pred, q_pred, x_label, q_label, per_image, points, offsets, intrinsics, sizes

    def test_reprojection_module_pixels(self):
        x_pred, q_pred, x_label, q_label, per_image, points, offsets, intrinsics, sizes = self.scene([40, 0, 25, 30])
        zero = torch.zeros(len(per_image))
        bounds = torch.stack([zero, sizes[:, 0], zero, sizes[:, 1]], 1)
        for norm, margin in [("l1", 0.0), ("l2", 8.0), ("tukey:20", 0.0)]:
            module = geomloss.ReprojectionLoss(norm=norm, margin=margin)

            def plain(x, q):
                loss, count = plain_reprojection(x, q, x_label, q_label, per_image, intrinsics, bounds, norm, margin)
                return loss.sum() / (count > 0).sum()

            self.assert_same(lambda x, q: module(x, q, x_label, q_label, per_image, intrinsics, sizes), plain,
                             [x_pred, q_pred])
            # The packed form and the list form are the same call.
            packed = module(x_pred, q_pred, x_label, q_label, points, intrinsics, sizes, offsets=offsets)
            self.assertEqual(packed.item(), module(x_pred, q_pred, x_label, q_label, per_image, intrinsics, sizes).item())
            self.gradcheck(lambda x, q: module(x, q, x_label, q_label, per_image, intrinsics, sizes),
                           (x_pred.clone().requires_grad_(), q_pred.clone().requires_grad_()))
        loss, count = geomloss.ReprojectionLoss().per_image(x_pred, q_pred, x_label, q_label, per_image, intrinsics, sizes)
        self.assertEqual(count[1].item(), 0)
        self.assertEqual(loss[1].item(), 0.0)

    def test_reprojection_module_identity_intrinsics(self):
        x_pred, q_pred, x_label, q_label, per_image, _, _, intrinsics, sizes = self.scene([50, 35, 45])
        fx, fy, cx, cy = intrinsics.unbind(1)
        w, h = sizes.unbind(1)
        bounds = torch.stack([-cx / fx, (w - cx) / fx, -cy / fy, (h - cy) / fy], 1)
        identity = torch.tensor([[1.0, 1.0, 0.0, 0.0]], dtype=torch.float64).expand(3, 4)
        for margin in [0.0, 0.05]:
            module = geomloss.ReprojectionLoss(norm="l1", margin=margin, identity_intrinsics=True)
            loss, count = module.per_image(x_pred, q_pred, x_label, q_label, per_image, intrinsics, sizes)
            ref_loss, ref_count = plain_reprojection(x_pred, q_pred, x_label, q_label, per_image, identity, bounds,
                                                     "l1", margin)
            torch.testing.assert_close(count, ref_count)
            torch.testing.assert_close(loss, ref_loss, rtol=1e-9, atol=1e-12)
            self.gradcheck(lambda x, q: module(x, q, x_label, q_label, per_image, intrinsics, sizes),
                           (x_pred.clone().requires_grad_(), q_pred.clone().requires_grad_()))
        # Some points of the random scenes lie outside the real image: the border test is on.
        unbounded = torch.tensor([[-math.inf, math.inf, -math.inf, math.inf]] * 3, dtype=torch.float64)
        _, all_count = plain_reprojection(x_pred, q_pred, x_label, q_label, per_image, identity, unbounded, "l1", 0.0)
        self.assertLess(int(count.sum()), int(all_count.sum()))

    def test_identity_bounds_by_hand(self):
        # A camera at the origin looking down +z, fx = 100, cx = 20, width 200: the normalised
        # image spans u in [-0.2, 1.8]. A point at u = 1.79 is used, one at u = 1.81 is not.
        zeros = torch.zeros(1, 3, dtype=torch.float64)
        q = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
        points = [torch.tensor([[1.79, 0.0, 1.0], [1.81, 0.0, 1.0], [-0.19, 0.1, 1.0], [-0.21, 0.1, 1.0]],
                               dtype=torch.float64)]
        intrinsics = torch.tensor([[100.0, 100.0, 20.0, 50.0]], dtype=torch.float64)
        sizes = torch.tensor([[200.0, 100.0]], dtype=torch.float64)
        module = geomloss.ReprojectionLoss(identity_intrinsics=True)
        x_pred = torch.tensor([[0.0, 0.0, -1.0]], dtype=torch.float64)  # 1 m back: u halves
        _, count = module.per_image(zeros, q, zeros, q, points, intrinsics, sizes)
        self.assertEqual(count.tolist(), [2])
        loss, count = module.per_image(x_pred, q, zeros, q, points, intrinsics, sizes)
        self.assertEqual(count.tolist(), [4])  # all within the borders from twice as far
        self.assertAlmostEqual(loss.item(), (1.79 / 2 + 1.81 / 2 + (0.19 / 2 + 0.05) + (0.21 / 2 + 0.05)) / 4, places=12)
        torch.testing.assert_close(geomloss.image_bounds(intrinsics, sizes, True),
                                   torch.tensor([[-0.2, 1.8, -0.5, 0.5]], dtype=torch.float64))

    def test_errors_carry_the_operator_message(self):
        x_pred, q_pred, x_label, q_label = self.poses
        with self.assertRaisesRegex(RuntimeError, r"beta_loss: q_pred must have shape \[B, 4\]"):
            geomloss.beta_loss(x_pred, q_pred[:, :3], x_label, q_label)
        with self.assertRaisesRegex(RuntimeError, "unknown norm 'l3'"):
            geomloss.position_loss(x_pred, x_label, "l3")
        with self.assertRaisesRegex(ValueError, "offsets"):
            geomloss.ReprojectionLoss()(x_pred, q_pred, x_label, q_label, torch.zeros(3, 3), torch.ones(6, 4),
                                        torch.ones(6, 2))


if __name__ == "__main__":
    unittest.main(verbosity=2)
