"""The geomloss operators as Python functions.

Each calls the registered operator ``torch.ops.geomloss.<name>`` (libgeomloss/torch/README.md), the
same CPU kernels the C++ trainer runs. Conventions (docs/losses.md): a pose is (x, q), x the
camera centre [B, 3] in world coordinates, q a Hamilton quaternion [B, 4] (w, x, y, z) rotating
world into camera coordinates; a world point g is seen at pixel K R(q) (g - x). Every output is
per sample, [B]; take the mean for a batch loss (or use the modules of geomloss.nn).

Inputs are CPU tensors; all floating inputs share one dtype (float32, or float64 for
gradcheck). Gradients flow to the predictions (and s_x, s_q); labels, points and intrinsics are
constants. A bad input raises RuntimeError naming the operator and the argument, e.g.
``reprojection_loss: q_pred must have shape [B, 4] = [3, 4] (B from x_pred), got [3, 3]``.

Norms: "l1" (default), "l2", "l2sq", "huber[:delta]", "tukey[:c]".
"""
import torch


def _op(name):
    return getattr(torch.ops.geomloss, name)


def position_loss(x_pred, x_label, norm="l1"):
    """``||x_label - x_pred||_norm`` per sample.

    Schema: ``position_loss(Tensor x_pred, Tensor x_label, str norm="l1") -> Tensor``.
    x_pred, x_label: [B, 3]. Returns [B].
    """
    return _op("position_loss")(x_pred, x_label, norm)


def orientation_loss(q_pred, q_label, norm="l1"):
    """``||q_label - q_pred / |q_pred| ||_norm`` per sample (paper eq. 2).

    Schema: ``orientation_loss(Tensor q_pred, Tensor q_label, str norm="l1") -> Tensor``.
    q_pred, q_label: [B, 4] (w, x, y, z). The label is normalised and put on the w >= 0
    hemisphere, so q_label and -q_label give the same loss. Returns [B].
    """
    return _op("orientation_loss")(q_pred, q_label, norm)


def beta_loss(x_pred, q_pred, x_label, q_label, beta=500.0, norm="l1"):
    """``L_x + beta L_q`` per sample (paper eq. 3).

    Schema: ``beta_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label,
    float beta=500., str norm="l1") -> Tensor``. Returns [B].
    """
    return _op("beta_loss")(x_pred, q_pred, x_label, q_label, float(beta), norm)


def homoscedastic_loss(x_pred, q_pred, x_label, q_label, s_x, s_q, norm="l1"):
    """``L_x exp(-s_x) + s_x + L_q exp(-s_q) + s_q`` per sample (paper eq. 6).

    Schema: ``homoscedastic_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label,
    Tensor s_x, Tensor s_q, str norm="l1") -> Tensor``. s_x, s_q: 0-dim or [1] tensors of the
    batch's dtype (the learned log variances; gradients flow to them). Returns [B].
    """
    return _op("homoscedastic_loss")(x_pred, q_pred, x_label, q_label, s_x, s_q, norm)


def quaternion_angle_error(q1, q2):
    """The geodesic angle between the rotations of q1 and q2, in degrees, in [0, 180].

    Schema: ``quaternion_angle_error(Tensor q1, Tensor q2) -> Tensor``. q1, q2: [B, 4];
    neither needs to be unit, q and -q are the same rotation. Returns [B].
    """
    return _op("quaternion_angle_error")(q1, q2)


def reprojection_loss(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds,
                      norm="l1", margin=0.0):
    """The reprojection loss of a packed batch of B images (paper 3.4), per image.

    Schema: ``reprojection_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label,
    Tensor points, Tensor offsets, Tensor intrinsics, Tensor image_bounds, str norm="l1",
    float margin=0.) -> (Tensor loss, Tensor count)``.

    points [P, 3] world points, image b's are ``points[offsets[b]:offsets[b + 1]]``; offsets
    [B + 1] int64 (0, non-decreasing, ending at P); intrinsics [B, 4] (fx, fy, cx, cy), fx, fy > 0;
    image_bounds [B, 4] (u_min, u_max, v_min, v_max in the coordinates of the intrinsics: 0 w 0 h in
    pixels, or with K = I the real image's borders -cx/fx (w - cx)/fx -cy/fy (h - cy)/fy; +-inf
    leaves a side untested). Returns
    (loss [B], count [B] int64): loss[b] is the mean over image b's used points of the norm of
    pi(x_pred, q_pred, g) - pi(x_label, q_label, g), count[b] how many were used. A point is used
    when it is in front of both cameras and its predicted projection lies in [u_min - margin,
    u_max + margin] x [v_min - margin, v_max + margin]; an image with none gives 0 and count 0.
    geomloss.nn.ReprojectionLoss packs these inputs from per-image tensors.
    """
    return _op("reprojection_loss")(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                                    image_bounds, norm, float(margin))
