#!/usr/bin/env python3
"""PoseNet in a plain PyTorch loop with geomloss: a torchvision ResNet-18 regresses the camera
centre x and quaternion q from geomloss.Dataset's images, first with the learned weighting
(HomoscedasticLoss, s_x = 0 and s_q = -3 to start), then fine-tuned with the reprojection loss:
the paper's two-step scheme (section 5.2), as `geomloss train --two-step` runs it in C++.

  PYTHONPATH=PREFIX/lib/python3/dist-packages /usr/bin/python3 train_posenet.py --data DIR
"""
import argparse

import torch
import torchvision

import geomloss


def forever(loader):
    while True:
        yield from loader


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, help="dataset directory (geomloss import / synth)")
    p.add_argument("--iterations", type=int, default=500, help="per stage")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--resize", type=int, default=256)
    p.add_argument("--crop", type=int, default=224)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", help="where to save the network's state_dict")
    args = p.parse_args()

    torch.manual_seed(args.seed)
    data = geomloss.Dataset(args.data, "train", resize=args.resize, crop=args.crop, seed=args.seed)
    batches = forever(torch.utils.data.DataLoader(data, batch_size=args.batch, shuffle=True, drop_last=True,
                                                  collate_fn=geomloss.collate))
    net = torchvision.models.resnet18(weights=None, num_classes=7)  # fc: 512 -> (x, q)
    sigma = geomloss.HomoscedasticLoss()
    reprojection = geomloss.ReprojectionLoss()

    for stage, criterion in (("sigma", sigma), ("reprojection", reprojection)):
        # A fresh Adam per stage; s_x and s_q learn with the network in the first.
        optimiser = torch.optim.Adam(list(net.parameters()) + list(criterion.parameters()), lr=args.lr)
        for iteration in range(1, args.iterations + 1):
            b = next(batches)
            out = net(b["images"])
            x, q = out[:, :3], torch.nn.functional.normalize(out[:, 3:], dim=1)
            if criterion is sigma:
                loss = sigma(x, q, b["x"], b["q"])
            else:
                loss = reprojection(x, q, b["x"], b["q"], b["points"], b["intrinsics"], b["image_sizes"],
                                    offsets=b["offsets"])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            print(f"{stage} {iteration} loss {loss.item():.6g}", flush=True)
    if args.out:
        torch.save(net.state_dict(), args.out)


if __name__ == "__main__":
    main()
