// A trained network as TorchScript (`geomloss export`, geomloss.load_run in Python): a file
// that plain `torch.jit.load` (Python or C++) reads without geomloss, for inference anywhere.
//
//   forward(images [B, 3, crop, crop] float32, RGB in [-1, 1]) -> (x [B, 3], q [B, 4])
//
// x and q as PoseNet gives them: the camera centre in the dataset's centred label frame (add
// metadata.frame_offset for the model's frame) and the unit quaternion w, x, y, z (world to
// camera). Images are prepared as for `geomloss eval`: the shortest side resized to the run's
// resize, the centre crop of the run's crop, p / 127.5 - 1. The network is traced in eval mode
// at crop x crop; its parameters are the module's parameters (names with "." written "__").
// Attributes beside them: settings_json (the run's settings.json text), s_x, s_q (the learned
// log variances; 0 when not learned), resize and crop.
#pragma once

#include <filesystem>

#include "geomloss/trainers/prediction.h"

namespace geomloss::trainers {

// Writes `out` (replaced if it exists). The run's model must be on the CPU. std::runtime_error
// naming the file when it cannot be written.
void export_torchscript(LoadedRun& run, const std::filesystem::path& out);

}  // namespace geomloss::trainers
