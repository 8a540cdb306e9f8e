"""A dataset directory (docs/formats.md) as a torch.utils.data.Dataset, through the C++ readers
and the C++ trainer's own data pipeline (trainers/batch_loader.h), so every tensor is the one
`geomloss train` would see for the same image and crop, bit for bit."""
import torch

from . import _geomloss


class Dataset(torch.utils.data.Dataset):
    """One split ("train" or "test") of a dataset directory that `geomloss import` or
    `geomloss synth` wrote.

    dataset[i] is a dict:
      image       [3, crop, crop] float32, RGB in [-1, 1]: the image's shortest side resized to
                  `resize`, then a crop x crop crop (random_crop: a uniformly random corner drawn
                  from torch's generator; else the centre, as `geomloss eval`)
      x, q        [3], [4] float32: the pose label, the camera centre in the dataset's centred
                  frame (centre - frame_offset) and the unit world-to-camera quaternion (w, x, y,
                  z) on the w >= 0 hemisphere
      points      [P, 3] float32: the points the image sees (up to points_per_image, the
                  trainer's deterministic subsample for `seed`), in the same centred frame
      intrinsics  [4] float32: fx, fy, cx, cy of the crop in pixels
      image_size  [2] float32: the crop's width and height
      index, name, crop: the sample's position, image name and crop corner (x0, y0)
    (points, intrinsics and image_size only with points=True.) geomloss.collate stacks such dicts
    into the trainer's batch layout.

    Errors in the directory or an image raise geomloss.FormatError naming the file (and line).
    """

    def __init__(self, dir, split="train", resize=256, crop=224, random_crop=None, points=True,
                 points_per_image=512, seed=1):
        self.split = split
        self.resize = int(resize)
        self.crop = int(crop)
        self.random_crop = (split == "train") if random_crop is None else bool(random_crop)
        self.points = bool(points)
        self._split = _geomloss._Dataset(str(dir), split, self.resize, self.crop, self.points,
                                         int(points_per_image), int(seed))
        info = self._split.info()
        self.names = list(info["names"])
        self.image_ids = list(info["image_ids"])
        # The mean training centre: add it to a predicted x for the model's own frame.
        self.frame_offset = torch.tensor(info["frame_offset"], dtype=torch.float64)
        self.images_dir = str(info["images_dir"])
        self.units = info["units"]

    def __len__(self):
        return len(self._split)

    def crop_corner(self, index):
        """The top-left corner (x0, y0) of the crop dataset[index] takes."""
        width, height = self._split.resized_size(index)
        if not self.random_crop:
            return (width - self.crop) // 2, (height - self.crop) // 2
        x0 = int(torch.randint(0, width - self.crop + 1, ()).item())
        y0 = int(torch.randint(0, height - self.crop + 1, ()).item())
        return x0, y0

    def item(self, index, x0, y0):
        """dataset[index] with the crop at (x0, y0) of the resized image."""
        batch = self._split.item(index, x0, y0)
        out = {"image": torch.from_numpy(batch["images"][0]),
               "x": torch.from_numpy(batch["x"][0]),
               "q": torch.from_numpy(batch["q"][0]),
               "index": index, "name": self.names[index], "crop": (x0, y0)}
        if "points" in batch:
            out["points"] = torch.from_numpy(batch["points"])
            out["intrinsics"] = torch.from_numpy(batch["intrinsics"][0])
            bounds = torch.from_numpy(batch["image_bounds"][0])
            out["image_bounds"] = bounds
            # The crop in pixels (this Dataset's intrinsics are the crop's pixel intrinsics).
            out["image_size"] = torch.stack([bounds[1] - bounds[0], bounds[3] - bounds[2]]).float()
        return out

    def __getitem__(self, index):
        if not isinstance(index, int):
            index = int(index)
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(f"Dataset: index {index} out of range for {len(self)} images")
        return self.item(index, *self.crop_corner(index))


def collate(items):
    """Stacks dataset items into the layout of the C++ trainer's batches (trainers::Batch):
    images [B, 3, crop, crop], x [B, 3], q [B, 4] and, with points, points [P, 3] (concatenated),
    offsets [B + 1] int64 (image b's points are points[offsets[b]:offsets[b + 1]]), intrinsics
    [B, 4], image_bounds [B, 4] (as the trainer's batch) and image_sizes [B, 2] (the crops' w, h);
    plus indices, names and crops. Use it as a DataLoader's collate_fn.
    """
    if not items:
        raise ValueError("collate: no items")
    batch = {"images": torch.stack([it["image"] for it in items]),
             "x": torch.stack([it["x"] for it in items]),
             "q": torch.stack([it["q"] for it in items]),
             "indices": [it["index"] for it in items],
             "names": [it["name"] for it in items],
             "crops": [it["crop"] for it in items]}
    if "points" in items[0]:
        counts = [int(it["points"].shape[0]) for it in items]
        batch["points"] = torch.cat([it["points"] for it in items])
        batch["offsets"] = torch.tensor([0] + counts, dtype=torch.int64).cumsum(0)
        batch["intrinsics"] = torch.stack([it["intrinsics"] for it in items])
        batch["image_bounds"] = torch.stack([it["image_bounds"] for it in items])
        batch["image_sizes"] = torch.stack([it["image_size"] for it in items])
    return batch
