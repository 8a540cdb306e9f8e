// Heap policy for training: keep freed memory in the process.
//
// A PoseNet step allocates and frees the same large activation buffers every iteration (tens
// of MB each at batch 64, 224 x 224). glibc serves blocks above its mmap threshold (at most
// 32 MB) with mmap and returns them with munmap, so every step page-faults its activations in
// again and the kernel zeroes them: measured on GoogLeNet at batch 16, 2 cores, the forward
// pass took 976 ms with the default policy and 254 ms with this one (bench/train_step_bench).
#pragma once

namespace geomloss::trainers {

// Serves large blocks from the heap and never trims it, so freed activations are reused
// by the next step. The training step allocates on the main thread (glibc's main arena, no
// size limit); a loader thread's block above glibc's 64 MB per-thread heap is still mmap'd
// (a 64 x 3 x 224 x 224 float batch is 38 MB and is not). Process-wide and idempotent; the peak resident memory then stays
// allocated until the process ends (a trainer's usage is flat across steps anyway).
// No-op where the C library has no mallopt.
void retain_freed_memory();

}  // namespace geomloss::trainers
