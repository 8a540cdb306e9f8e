// Smooth random functions of time for the camera trajectories, and frame assembly.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/random.h"
#include "geomloss/synthetic/types.h"

namespace geomloss::synthetic::detail {

constexpr double kPi = 3.14159265358979323846;
inline double deg(double d) { return d * kPi / 180.0; }

// A sum of three sinusoids with random frequencies around `frequency` (Hz) and random
// phases; its values stay within [-amplitude, amplitude].
struct SmoothNoise {
  double amp[3] = {0, 0, 0}, freq[3] = {0, 0, 0}, phase[3] = {0, 0, 0};

  static SmoothNoise make(Rng& rng, double amplitude, double frequency) {
    SmoothNoise n;
    const double w[3] = {0.55, 0.3, 0.15};
    for (int k = 0; k < 3; ++k) {
      n.amp[k] = amplitude * w[k];
      n.freq[k] = frequency * (k + 1) * rng.uniform(0.7, 1.3);
      n.phase[k] = rng.uniform(0, 2 * kPi);
    }
    return n;
  }
  double operator()(double t) const {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += amp[k] * std::sin(2 * kPi * freq[k] * t + phase[k]);
    return s;
  }
};

// A sequence's own lighting: within +-4 % of gain and gamma and +-2 % of colour. Within a
// sequence the lighting drifts (LightingDrift). Lightings fixed per sequence and as far apart
// as +-25 % of gain let a network trained from scratch on a handful of sequences tell them
// apart by their lighting alone: PoseNet on the street then put a test walk near the training
// walk whose lighting it resembled (median error 24 m; 9.7 m with the lighting off), which
// colour jitter in training did not undo (17 m at strength 0.25).
inline Lighting random_lighting(Rng& rng) {
  Lighting l;
  l.gain = rng.uniform(0.96, 1.04);
  l.gamma = rng.uniform(0.96, 1.04);
  for (double& c : l.cast) c = rng.uniform(0.98, 1.02);
  return l;
}

// Clouds passing and the camera's auto exposure: the lighting changes slowly over a sequence
// (gain within +-15 %, gamma +-10 %, colour +-4 %, over tens of seconds), the same in law for
// every sequence, so over a walk it averages out and says nothing of which walk it is.
struct LightingDrift {
  SmoothNoise gain, gamma, cast[3];
  static LightingDrift make(Rng& rng) {
    LightingDrift d;
    d.gain = SmoothNoise::make(rng, 0.15, 1.0 / 40);
    d.gamma = SmoothNoise::make(rng, 0.1, 1.0 / 50);
    for (auto& c : d.cast) c = SmoothNoise::make(rng, 0.04, 1.0 / 60);
    return d;
  }
  Lighting at(const Lighting& base, double t) const {
    Lighting l = base;
    l.gain *= 1 + gain(t);
    l.gamma *= std::exp(gamma(t));
    for (int c = 0; c < 3; ++c) l.cast[static_cast<std::size_t>(c)] *= 1 + cast[c](t);
    return l;
  }
};

// Frames at times (i + 0.5) * duration / n of the trajectory pose(t), t in seconds from the
// sequence start; frame.time adds `time_offset` (the sequence's clock on the scene's time line)
// and frame.lighting is lighting(t).
inline std::vector<Frame> sample_frames(const std::function<Pose(double)>& pose, double duration, int n,
                                        double exposure_s, double time_offset, int sequence, int first_index,
                                        const std::function<Lighting(double)>& lighting) {
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * duration / n;
    Frame f;
    f.index = first_index + i;
    f.sequence = sequence;
    f.time = time_offset + t;
    f.exposure_s = exposure_s;
    f.pose = pose(t);
    f.exposure_start = pose(t - 0.5 * exposure_s);
    f.exposure_end = pose(t + 0.5 * exposure_s);
    f.lighting = lighting(t);
    frames.push_back(f);
  }
  return frames;
}

// Sequence s of a preset's n_train training then n_test test sequences, sampled from pose_at:
// the naming, lighting and frame-count rules every preset shares. The lighting is drawn from
// traj after the caller's trajectory draws; *next_index advances past the new frames.
inline Sequence make_sequence(const std::function<Pose(double)>& pose_at, double duration,
                              double exposure_s, int s, int n_train, int n_test,
                              int frames_per_sequence, const PresetOptions& o, Rng& traj,
                              int* next_index) {
  const bool test = s >= n_train;
  const int k = test ? s - n_train : s;  // position within its split
  Sequence seq;
  seq.test = test;
  seq.name = std::string(test ? "test" : "train") + "_" + std::to_string(k);
  seq.lighting = s == 0 ? Lighting{} : random_lighting(traj);
  // The drift from a generator of its own, so the trajectories drawn after it stay as they were.
  Rng drift_rng(hash_seed({o.seed, 0x6c69676874ULL, static_cast<std::uint64_t>(s)}));
  const LightingDrift drift = LightingDrift::make(drift_rng);
  const int total = test ? o.test_frames : o.train_frames;
  const int n_frames = total < 0 ? frames_per_sequence : spread_frames(total, test ? n_test : n_train, k);
  const Lighting base = seq.lighting;
  seq.frames = sample_frames(pose_at, duration, n_frames, exposure_s, 1000.0 * s, s, *next_index,
                             [&](double t) { return drift.at(base, t); });
  *next_index += n_frames;
  return seq;
}

}  // namespace geomloss::synthetic::detail
