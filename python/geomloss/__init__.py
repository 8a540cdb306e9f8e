"""geomloss: the losses of Kendall & Cipolla, "Geometric loss functions for camera pose regression
with deep learning" (CVPR 2017), for PyTorch, and the dataset directories, models and trained runs
of the geomloss toolkit.

  ops         position_loss, orientation_loss, beta_loss, homoscedastic_loss,
              quaternion_angle_error, reprojection_loss (the C++ operators, with gradients)
  modules     BetaLoss, HomoscedasticLoss (learned s_x, s_q), ReprojectionLoss
  data        Dataset (a split of a dataset directory, through the C++ pipeline), collate
  files       read_model (COLMAP, NVM, Bundler as numpy arrays), load_run (a trained run as a
              torch module)
  errors      FormatError (a ValueError) for bad files, with the C++ message naming the file,
              the line or byte offset and what was expected

Conventions (docs/losses.md): a pose is (x, q), x the camera centre, q = (w, x, y, z) rotating
world into camera coordinates; a world point g is seen at pixel K R(q) (g - x).
"""
import torch

from . import _geomloss

# The operators are registered when _geomloss loads the libgeomloss_torch.so it links (beside
# the package in the build tree, PREFIX/lib when installed); loading it through torch as well
# records it in torch.ops.loaded_libraries.
torch.ops.load_library(_geomloss.ops_library_path())

from ._geomloss import FormatError  # noqa: E402
from .data import Dataset, collate  # noqa: E402
from .nn import BetaLoss, HomoscedasticLoss, ReprojectionLoss, image_bounds, pack_reprojection_inputs  # noqa: E402
from .ops import (beta_loss, homoscedastic_loss, orientation_loss, position_loss,  # noqa: E402
                  quaternion_angle_error, reprojection_loss)
from .runs import TrainedPoseNet, load_run  # noqa: E402


def read_model(path, bundler_list=None):
    """A structure-from-motion model as numpy arrays, read by the C++ readers: a COLMAP model
    folder (.bin or .txt), a VisualSFM .nvm file (its first model) or a Bundler .out file (with
    its list.txt, found beside it unless bundler_list names it).

    Returns a dict: "format" ("colmap", "nvm", "bundler"); "cameras": id, model (names as
    COLMAP's), width, height, params (one array per camera); "images": id, name, camera_id, q
    [N, 4] (w, x, y, z, world to camera), t [N, 3] (t = -R c), centre [N, 3], points2D (one [K, 2]
    array of pixels per image) and point3D_id (one [K] array per image, -1 for none); "points3D":
    id, xyz [P, 3], rgb [P, 3] uint8, error, track_length; "unregistered" (Bundler cameras without
    a pose). Records are in ascending id. Raises FormatError naming the file and line or byte
    offset on bad input.
    """
    return _geomloss.read_model(str(path), "" if bundler_list is None else str(bundler_list))


__all__ = ["BetaLoss", "Dataset", "FormatError", "HomoscedasticLoss", "ReprojectionLoss",
           "TrainedPoseNet", "beta_loss", "collate", "homoscedastic_loss", "image_bounds",
           "load_run", "orientation_loss", "pack_reprojection_inputs", "position_loss",
           "quaternion_angle_error", "read_model", "reprojection_loss"]
