#!/usr/bin/python3
"""PoseNet training steps in Python PyTorch: the baseline of bench/train_step_bench.cpp.

The same networks, batch, data and optimiser as the C++ trainer (docs/training.md), written the
way a PyTorch user would: torchvision's DataLoader with worker processes reading the PNG files
with PIL, Resize + RandomCrop + ToTensor + Normalize(0.5, 0.5) (pixels to [-1, 1]), the model
in train mode, the beta-weighted L1 loss (paper eq. (2)) with tensor ops, Adam.

  /usr/bin/python3 bench/python/train_step.py --labels LABELS.csv --backbone compact \
      --batch 64 --warmup 2 --steps 8 [--channels-last]

LABELS.csv (written by the C++ bench): one line per training image, "path,x,y,z,qw,qx,qy,qz"
(label-frame centre, unit quaternion w >= 0). After the timed steps it prints two lines: the
mean ms per step in each phase, "data_ms=... forward_ms=... loss_ms=... backward_ms=... adam_ms=...",
then "images_per_s=... step_s=... steps=... batch=... threads=... parameters=..." (parameters:
the model's parameter count, which the C++ side compares with its own).
"""
import argparse
import csv
import math
import sys
import time

import torch
import torch.nn as nn
from PIL import Image
from torch.utils.data import BatchSampler, DataLoader, Dataset, Sampler
from torchvision import models, transforms


class PoseImages(Dataset):
    def __init__(self, rows, resize, crop):
        self.rows = rows
        self.transform = transforms.Compose([
            transforms.Resize(resize),
            transforms.RandomCrop(crop),
            transforms.ToTensor(),
            transforms.Normalize((0.5, 0.5, 0.5), (0.5, 0.5, 0.5)),
        ])

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, i):
        path, x, q = self.rows[i]
        with Image.open(path) as im:
            image = self.transform(im.convert("RGB"))
        return image, torch.tensor(x), torch.tensor(q)


class EndlessPermutations(Sampler):
    """A new random permutation every epoch, without end: the workers keep prefetching across
    epoch boundaries, as the C++ loader does (a plain shuffled DataLoader would restart, and
    stall, at every epoch of this small set)."""

    def __init__(self, n, seed):
        self.n = n
        self.generator = torch.Generator().manual_seed(seed)

    def __iter__(self):
        while True:
            yield from torch.randperm(self.n, generator=self.generator).tolist()


class Compact(nn.Module):
    """Twin of trainers/src/backbones.cpp CompactImpl: five stride-2 3x3 conv (no bias) + BN +
    ReLU, 24-256 channels, 4x4 adaptive average pool, flattened (4096 features)."""

    def __init__(self):
        super().__init__()
        channels = [3, 24, 48, 96, 192, 256]
        layers = []
        for i in range(5):
            layers += [nn.Conv2d(channels[i], channels[i + 1], 3, stride=2, padding=1, bias=False),
                       nn.BatchNorm2d(channels[i + 1]), nn.ReLU()]
        self.layers = nn.Sequential(*layers)
        self.feature_size = 256 * 16

    def forward(self, x):
        return nn.functional.adaptive_avg_pool2d(self.layers(x), (4, 4)).flatten(1)


def googlenet():
    # torchvision's tree as the C++ GoogLeNet: no aux heads, no input transform, fc removed
    # (its forward ends with the 0.2 dropout, as ours).
    net = models.googlenet(weights=None, aux_logits=False, transform_input=False, init_weights=True)
    net.fc = nn.Identity()
    net.feature_size = 1024
    return net


class PoseNet(nn.Module):
    """Twin of trainers/src/posenet.cpp: backbone, Linear(features, 7), bias at q = (1, 0, 0, 0),
    quaternion divided by its norm."""

    def __init__(self, backbone):
        super().__init__()
        self.backbone = backbone
        self.pose = nn.Linear(backbone.feature_size, 7)
        with torch.no_grad():
            self.pose.bias.zero_()
            self.pose.bias[3] = 1.0

    def forward(self, images):
        out = self.pose(self.backbone(images))
        q = out[:, 3:7]
        return out[:, 0:3], q / q.norm(dim=1, keepdim=True).clamp_min(1e-12)


def beta_loss(x, q, x_label, q_label, beta):
    """Mean over the batch of ||x_label - x||_1 + beta ||q_label - q / |q|||_1, the label
    normalised and on the w >= 0 hemisphere (as geomloss::torch_ops::beta_loss, norm l1)."""
    q_label = q_label / q_label.norm(dim=1, keepdim=True)
    q_label = torch.where(q_label[:, :1] < 0, -q_label, q_label)
    loss_x = (x_label - x).abs().sum(dim=1)
    loss_q = (q_label - q / q.norm(dim=1, keepdim=True)).abs().sum(dim=1)
    return (loss_x + beta * loss_q).mean()


def read_labels(path):
    rows = []
    with open(path, newline="") as f:
        for line_no, row in enumerate(csv.reader(f), start=1):
            if len(row) != 8:
                raise SystemExit(f"{path}:{line_no}: expected 8 fields path,x,y,z,qw,qx,qy,qz, got {len(row)}")
            try:
                values = [float(v) for v in row[1:]]
            except ValueError as e:
                raise SystemExit(f"{path}:{line_no}: {e}")
            rows.append((row[0], values[0:3], values[3:7]))
    if not rows:
        raise SystemExit(f"{path}: no training images")
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--labels", required=True)
    p.add_argument("--backbone", choices=["compact", "googlenet"], required=True)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--steps", type=int, default=12)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--beta", type=float, default=500.0)
    p.add_argument("--resize", type=int, default=256)
    p.add_argument("--crop", type=int, default=224)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--channels-last", action="store_true",
                   help="model and images in channels-last (NHWC), as the C++ trainer runs on the CPU")
    a = p.parse_args()

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rows = read_labels(a.labels)
    if len(rows) < a.batch:
        raise SystemExit(f"{a.labels}: {len(rows)} images, fewer than the batch {a.batch}")
    loader = DataLoader(PoseImages(rows, a.resize, a.crop),
                        batch_sampler=BatchSampler(EndlessPermutations(len(rows), a.seed), a.batch, drop_last=True),
                        num_workers=a.workers, persistent_workers=a.workers > 0)
    model = PoseNet(Compact() if a.backbone == "compact" else googlenet())
    layout = torch.channels_last if a.channels_last else torch.contiguous_format
    model = model.to(memory_format=layout)
    model.train()
    optimizer = torch.optim.Adam(model.parameters(), lr=a.lr)

    batches = iter(loader)
    phases = dict.fromkeys(["data", "forward", "loss", "backward", "adam"], 0.0)
    for step in range(a.warmup + a.steps):
        if step == a.warmup:
            phases = dict.fromkeys(phases, 0.0)  # time only the steps after warm-up
        t0 = time.perf_counter()
        images, x_label, q_label = next(batches)
        t1 = time.perf_counter()
        x, q = model(images.contiguous(memory_format=layout))
        t2 = time.perf_counter()
        loss = beta_loss(x, q, x_label, q_label, a.beta)
        value = loss.item()  # the value a trainer logs
        if not math.isfinite(value):
            raise SystemExit(f"loss became {value} at step {step + 1}")
        t3 = time.perf_counter()
        optimizer.zero_grad()
        loss.backward()
        t4 = time.perf_counter()
        optimizer.step()
        t5 = time.perf_counter()
        for k, dt in zip(phases, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            phases[k] += dt
    seconds = sum(phases.values())
    print(" ".join(f"{k}_ms={1e3 * v / a.steps:.3f}" for k, v in phases.items()))
    print(f"images_per_s={a.steps * a.batch / seconds:.4f} step_s={seconds / a.steps:.6f} "
          f"steps={a.steps} batch={a.batch} threads={torch.get_num_threads()} "
          f"parameters={sum(t.numel() for t in model.parameters())}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
