"""The paper's losses as torch.nn.Modules over the geomloss operators (geomloss.ops).

Each module returns the batch's loss as a 0-dim tensor, as the C++ trainer computes it
(trainers/src/training.cpp): the mean over the batch for BetaLoss and HomoscedasticLoss, the mean
over the images that use at least one point for ReprojectionLoss.
"""
import math

import torch

from . import ops


class BetaLoss(torch.nn.Module):
    """``mean(L_x + beta L_q)`` (paper eq. 3; beta = 500 by default)."""

    def __init__(self, beta=500.0, norm="l1"):
        super().__init__()
        self.beta = float(beta)
        self.norm = norm

    def forward(self, x_pred, q_pred, x_label, q_label):
        return ops.beta_loss(x_pred, q_pred, x_label, q_label, self.beta, self.norm).mean()

    def extra_repr(self):
        return f"beta={self.beta}, norm={self.norm!r}"


class HomoscedasticLoss(torch.nn.Module):
    """``mean(L_x exp(-s_x) + s_x + L_q exp(-s_q) + s_q)`` (paper eq. 6) with learned s_x, s_q.

    s_x and s_q (log variances) are parameters, initialised to the paper's 0 and -3: give the
    module's parameters to the optimiser with the network's. They are cast to the inputs' dtype
    (a differentiable cast), so float64 inputs work without converting the module.
    """

    def __init__(self, s_x=0.0, s_q=-3.0, norm="l1"):
        super().__init__()
        self.s_x = torch.nn.Parameter(torch.tensor(float(s_x)))
        self.s_q = torch.nn.Parameter(torch.tensor(float(s_q)))
        self.norm = norm

    def forward(self, x_pred, q_pred, x_label, q_label):
        dtype = x_pred.dtype
        return ops.homoscedastic_loss(x_pred, q_pred, x_label, q_label, self.s_x.to(dtype),
                                      self.s_q.to(dtype), self.norm).mean()

    def extra_repr(self):
        return f"norm={self.norm!r}"


# ---- The packed inputs of the reprojection operator ---------------------------------------
# The one place that knows the operator's input schema: everything above the two functions below
# speaks of per-image points, the camera's intrinsics and the image's bounds
# (u_min, u_max, v_min, v_max) in the coordinates of the intrinsics handed to the operator.

def image_bounds(intrinsics, image_sizes, identity_intrinsics):
    """[B, 4] (u_min, u_max, v_min, v_max): the image's borders where the operator tests points.

    Pixel intrinsics: [0, w] x [0, h]. identity_intrinsics (the paper's K = I, normalised
    coordinates): the same borders of the real camera, [-cx/fx, (w - cx)/fx] x [-cy/fy,
    (h - cy)/fy]. A missing size (None) means no test: infinite bounds.
    """
    b = intrinsics.shape[0]
    if image_sizes is None:
        inf = math.inf
        return torch.tensor([[-inf, inf, -inf, inf]], dtype=intrinsics.dtype).expand(b, 4)
    w, h = image_sizes[:, 0].to(intrinsics.dtype), image_sizes[:, 1].to(intrinsics.dtype)
    if not identity_intrinsics:
        zero = torch.zeros_like(w)
        return torch.stack([zero, w, zero, h], 1)
    fx, fy, cx, cy = intrinsics.unbind(1)
    return torch.stack([-cx / fx, (w - cx) / fx, -cy / fy, (h - cy) / fy], 1)


def pack_reprojection_inputs(points, intrinsics, image_sizes, offsets=None, identity_intrinsics=False,
                             dtype=torch.float32):
    """(points [P, 3], offsets [B + 1], intrinsics [B, 4], image_bounds [B, 4]) for ops.reprojection_loss.

    points: a list of B tensors [P_b, 3], or one packed [P, 3] tensor with its offsets [B + 1].
    intrinsics [B, 4] (fx, fy, cx, cy) and image_sizes [B, 2] (w, h) in pixels of the image the
    points are seen in (geomloss.Dataset's "intrinsics" and "image_size"); image_sizes None: no
    bounds test. identity_intrinsics: the operator gets K = I and tests the normalised
    coordinates against the real image's borders (image_bounds).
    """
    if isinstance(points, (list, tuple)):
        if offsets is not None:
            raise ValueError("ReprojectionLoss: give offsets only with packed points, not with a list")
        counts = [int(p.shape[0]) for p in points]
        offsets = torch.tensor([0] + counts, dtype=torch.int64).cumsum(0)
        points = torch.cat([p.reshape(-1, 3) for p in points]) if points else torch.zeros(0, 3)
    elif offsets is None:
        raise ValueError("ReprojectionLoss: packed points [P, 3] need their offsets [B + 1]")
    points = points.to(dtype)
    intrinsics = intrinsics.to(dtype)
    if offsets.shape[0] != intrinsics.shape[0] + 1:
        raise ValueError(f"ReprojectionLoss: {offsets.shape[0] - 1} images of points but "
                         f"{intrinsics.shape[0]} rows of intrinsics")
    bounds = image_bounds(intrinsics, None if image_sizes is None else image_sizes.to(dtype),
                          identity_intrinsics)
    if identity_intrinsics:
        intrinsics = torch.tensor([[1.0, 1.0, 0.0, 0.0]], dtype=dtype).expand(intrinsics.shape[0], 4)
    return (points.contiguous(), offsets.to(torch.int64).contiguous(), intrinsics.contiguous(),
            bounds.to(torch.float64).contiguous())

# ---------------------------------------------------------------------------------------------


class ReprojectionLoss(torch.nn.Module):
    """The reprojection loss (paper 3.4): the mean over the images that use at least one point of
    each image's mean residual between the points projected by the predicted and the label pose.

    forward(x_pred, q_pred, x_label, q_label, points, intrinsics, image_sizes, offsets=None):
    points as a list of B tensors [P_b, 3] (each image's visible points, in the labels' frame) or
    packed [P, 3] with offsets [B + 1]; intrinsics [B, 4] (fx, fy, cx, cy) and image_sizes [B, 2]
    (w, h) in pixels of the image the network saw (geomloss.collate gives all of them).

    identity_intrinsics=True is the paper's K = I: residuals in normalised image coordinates,
    points tested against the real camera's borders (intrinsics and image_sizes still describe
    the real camera). margin: how far beyond the border (pixels, or normalised units with K = I)
    a predicted point is still used.
    """

    def __init__(self, norm="l1", margin=0.0, identity_intrinsics=False):
        super().__init__()
        self.norm = norm
        self.margin = float(margin)
        self.identity_intrinsics = bool(identity_intrinsics)

    def per_image(self, x_pred, q_pred, x_label, q_label, points, intrinsics, image_sizes, offsets=None):
        """(loss [B], count [B]) of ops.reprojection_loss."""
        packed = pack_reprojection_inputs(points, intrinsics, image_sizes, offsets,
                                          self.identity_intrinsics, x_pred.dtype)
        return ops.reprojection_loss(x_pred, q_pred, x_label.to(x_pred.dtype), q_label.to(x_pred.dtype),
                                     *packed, norm=self.norm, margin=self.margin)

    def forward(self, x_pred, q_pred, x_label, q_label, points, intrinsics, image_sizes, offsets=None):
        loss, count = self.per_image(x_pred, q_pred, x_label, q_label, points, intrinsics, image_sizes,
                                     offsets)
        used = (count > 0).sum().clamp_min(1).to(loss.dtype)
        return loss.sum() / used

    def extra_repr(self):
        return f"norm={self.norm!r}, margin={self.margin}, identity_intrinsics={self.identity_intrinsics}"
