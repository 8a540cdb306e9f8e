"""Trained runs (`geomloss train`'s RUN_DIR) in Python: the network as TorchScript."""
import json
import os
import tempfile

import torch

from . import _geomloss


class TrainedPoseNet(torch.nn.Module):
    """A trained PoseNet: forward(images [B, 3, crop, crop] in [-1, 1]) -> (x [B, 3], q [B, 4]),
    the pose in the dataset's centred label frame (add Dataset.frame_offset for the model's frame).

    network is the TorchScript module `geomloss export` writes (trainers/export.h), traced in
    eval mode; settings is the run's settings.json, s_x and s_q its learned log variances,
    resize and crop the image preparation it was trained with (geomloss.Dataset(dir, split,
    resize=model.resize, crop=model.crop, random_crop=False) gives its inputs).
    """

    def __init__(self, network, info):
        super().__init__()
        self.network = network
        self.settings = json.loads(info["settings_json"])
        self.s_x = float(info["s_x"])
        self.s_q = float(info["s_q"])
        self.checkpoint = str(info["checkpoint"])
        self.resize = int(self.settings["resize"])
        self.crop = int(self.settings["crop"])

    def forward(self, images):
        return self.network(images)


def load_run(run):
    """The network of a run directory (its final checkpoint, else the latest) or of a checkpoint
    file, as a TrainedPoseNet in eval mode on the CPU. Raises RuntimeError naming the file for a
    missing or unreadable checkpoint."""
    with tempfile.TemporaryDirectory(prefix="geomloss_run_") as tmp:
        path = os.path.join(tmp, "model.pt")
        info = _geomloss.export_torchscript(str(run), path)
        network = torch.jit.load(path)
    model = TrainedPoseNet(network, info)
    model.eval()
    return model
