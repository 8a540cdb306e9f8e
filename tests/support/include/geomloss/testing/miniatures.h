// Miniature, format-faithful copies of the paper's datasets, made from a synthetic render so
// that their images hold real SIFT features at the model's observations:
//
//   render_sfm_miniature   the synthetic street (exact poses), OpenCV SIFT in every image, and
//                          3-D points triangulated from SIFT matches between neighbouring
//                          training images with their known poses (as SfM would make them)
//   write_dubrovnik        the Cornell distribution's layout (datasets/dubrovnik.h): lists,
//                          bundle/bundle.{orig,db}.out, db/ (squeezed) and query/ key files,
//                          the photos in a separate folder
//   write_cambridge        a Cambridge Landmarks scene folder: seqN/frameNNNNN.png,
//                          dataset_train.txt, dataset_test.txt, reconstruction.nvm
//   write_seven_scenes     a 7-Scenes scene folder: seq-XX/frame-NNNNNN.{color.png,depth.png,
//                          pose.txt} at 640 x 480 (the importer's default intrinsics), a flat
//                          textured wall 2 m away, TrainSplit.txt, TestSplit.txt
//
// Header-only; a test including it links geomloss::synthetic, geomloss::sfm and OpenCV
// (core, imgproc, imgcodecs, features2d, calib3d).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/lowe_keys.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/gzip.h"

namespace geomloss::testing {

struct MiniatureImage {
  std::string stem;     // "f000": the image's own name part
  bool train = true;
  std::array<double, 4> q{1, 0, 0, 0};   // COLMAP: world to camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  cv::Mat bgr;                           // the render
  std::vector<cv::KeyPoint> keys;        // OpenCV SIFT on the decoded JPEG (pixel centres at integers)
  cv::Mat descriptors;                   // CV_32F, Lowe's integers 0..255
};

struct MiniatureTrack {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::vector<std::pair<std::size_t, std::size_t>> views;  // (image index, key index)
};

struct SfmMiniature {
  int width = 0, height = 0;
  double focal = 0;  // fx = fy, principal point at the image centre
  std::vector<MiniatureImage> images;
  std::vector<MiniatureTrack> tracks;
};

struct MiniatureOptions {
  int width = 320, height = 240;
  int train_frames = 24, test_frames = 6;
  int max_features = 4000;  // SIFT per image (as localizer::SiftOptions)
};

namespace detail {

inline Eigen::Matrix3d rotation_of(const std::array<double, 4>& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

// The scene-model pixel of camera point P (fx = fy = f, principal point (w/2, h/2)).
inline Eigen::Vector2d project(const SfmMiniature& m, const MiniatureImage& im, const Eigen::Vector3d& X) {
  const Eigen::Vector3d p = rotation_of(im.q) * X + im.t;
  return {m.focal * p.x() / p.z() + 0.5 * m.width, m.focal * p.y() / p.z() + 0.5 * m.height};
}

inline Eigen::Vector2d model_pixel(const cv::KeyPoint& k) { return {k.pt.x + 0.5, k.pt.y + 0.5}; }

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t a) { return parent[a] == a ? a : parent[a] = find(parent[a]); }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

inline std::string jpeg_bytes(const cv::Mat& bgr) {
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 95});
  return std::string(buf.begin(), buf.end());
}

}  // namespace detail

// Renders the street (no nuisances but lighting, so renders are clean), detects SIFT in each
// image as JPEG-decoded, and triangulates tracks from the training images.
inline SfmMiniature render_sfm_miniature(const std::filesystem::path& scratch, const MiniatureOptions& o = {}) {
  namespace gs = geomloss::synthetic;
  gs::PresetOptions po;
  po.seed = 3;
  po.train_sequences = 1;
  po.test_sequences = 1;
  // The middle quarter of each walk (x in about [-11, 11]), so neighbouring frames, about 1 m
  // apart, share most of their view: over the whole 88 m walk the panning camera leaves some
  // frames without a point seen twice.
  po.train_frames = 4 * o.train_frames;
  po.test_frames = 4 * o.test_frames;
  po.num_points = 500;
  gs::SyntheticDataset ds = gs::make_street(po);
  for (auto& seq : ds.sequences) {
    const std::size_t keep = seq.frames.size() / 4, first = (seq.frames.size() - keep) / 2;
    seq.frames.erase(seq.frames.begin() + static_cast<std::ptrdiff_t>(first + keep), seq.frames.end());
    seq.frames.erase(seq.frames.begin(), seq.frames.begin() + static_cast<std::ptrdiff_t>(first));
  }
  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(o.width, o.height, 60);
  wo.render.nuisances = gs::Nuisances::none();
  gs::write_synthetic_dataset(scratch, ds, wo);
  const datasets::Dataset rendered = datasets::read_dataset(scratch);

  SfmMiniature m;
  m.width = o.width;
  m.height = o.height;
  m.focal = wo.camera.fx;
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(o.max_features, 3, 0.04, 10, 1.6);
  std::size_t train_count = 0, test_count = 0;
  for (const auto* split : {&rendered.train, &rendered.test}) {
    for (sfm::image_t id : *split) {
      const sfm::Image& image = rendered.scene.images.at(id);
      MiniatureImage im;
      im.train = split == &rendered.train;
      char stem[16];
      std::snprintf(stem, sizeof stem, im.train ? "f%03zu" : "q%03zu", im.train ? train_count++ : test_count++);
      im.stem = stem;
      im.q = image.q;
      im.t = image.t;
      im.bgr = cv::imread((rendered.images_path() / image.name).string(), cv::IMREAD_COLOR);
      const std::string jpeg = detail::jpeg_bytes(im.bgr);
      const cv::Mat gray = cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_GRAYSCALE);
      sift->detectAndCompute(gray, cv::noArray(), im.keys, im.descriptors);
      m.images.push_back(std::move(im));
    }
  }

  // Matches between each training image and the next two: ratio test both ways, then the
  // triangulated point must lie in front of both and reproject within 1 px.
  std::vector<std::size_t> first_key(m.images.size() + 1, 0);
  for (std::size_t i = 0; i < m.images.size(); ++i) first_key[i + 1] = first_key[i] + m.images[i].keys.size();
  detail::UnionFind nodes(first_key.back());
  std::vector<bool> matched(first_key.back(), false);
  cv::BFMatcher matcher(cv::NORM_L2);
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    for (std::size_t j = i + 1; j < m.images.size() && j <= i + 2; ++j) {
      if (!m.images[i].train || !m.images[j].train) continue;
      const MiniatureImage &a = m.images[i], &b = m.images[j];
      if (a.keys.empty() || b.keys.empty()) continue;
      std::vector<std::vector<cv::DMatch>> ab, ba;
      matcher.knnMatch(a.descriptors, b.descriptors, ab, 2);
      matcher.knnMatch(b.descriptors, a.descriptors, ba, 2);
      for (const auto& pair : ab) {
        if (pair.size() < 2 || pair[0].distance > 0.8f * pair[1].distance) continue;
        const auto& back = ba[static_cast<std::size_t>(pair[0].trainIdx)];
        if (back.empty() || back[0].trainIdx != pair[0].queryIdx) continue;
        const std::size_t ka = static_cast<std::size_t>(pair[0].queryIdx), kb = static_cast<std::size_t>(pair[0].trainIdx);
        // Linear triangulation in normalised coordinates with the known poses.
        const Eigen::Vector2d pa = detail::model_pixel(a.keys[ka]), pb = detail::model_pixel(b.keys[kb]);
        Eigen::Matrix<double, 4, 4> A;
        int row = 0;
        for (const auto* v : {&a, &b}) {
          const Eigen::Vector2d& p = v == &a ? pa : pb;
          Eigen::Matrix<double, 3, 4> P;
          P.leftCols<3>() = detail::rotation_of(v->q);
          P.col(3) = v->t;
          const double x = (p.x() - 0.5 * m.width) / m.focal, y = (p.y() - 0.5 * m.height) / m.focal;
          A.row(row++) = x * P.row(2) - P.row(0);
          A.row(row++) = y * P.row(2) - P.row(1);
        }
        const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
        if (std::abs(h.w()) < 1e-12) continue;
        const Eigen::Vector3d X = h.head<3>() / h.w();
        bool good = true;
        for (const auto* v : {&a, &b}) {
          const Eigen::Vector3d c = detail::rotation_of(v->q) * X + v->t;
          const Eigen::Vector2d& p = v == &a ? pa : pb;
          good = good && c.z() > 0.5 && (detail::project(m, *v, X) - p).norm() < 1.0;
        }
        if (!good) continue;
        nodes.join(first_key[i] + ka, first_key[j] + kb);
        matched[first_key[i] + ka] = matched[first_key[j] + kb] = true;
      }
    }
  }
  // Tracks: connected keys, at most one per image, triangulated from their first two views
  // again and kept when every view reprojects within 1.5 px.
  std::map<std::size_t, std::vector<std::pair<std::size_t, std::size_t>>> components;
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    for (std::size_t k = 0; k < m.images[i].keys.size(); ++k) {
      if (matched[first_key[i] + k]) components[nodes.find(first_key[i] + k)].emplace_back(i, k);
    }
  }
  for (const auto& [root, views] : components) {
    bool one_per_image = true;
    for (std::size_t v = 1; v < views.size(); ++v) one_per_image = one_per_image && views[v].first != views[v - 1].first;
    if (!one_per_image || views.size() < 2) continue;
    Eigen::MatrixXd A(2 * views.size(), 4);
    for (std::size_t v = 0; v < views.size(); ++v) {
      const MiniatureImage& im = m.images[views[v].first];
      const Eigen::Vector2d p = detail::model_pixel(im.keys[views[v].second]);
      Eigen::Matrix<double, 3, 4> P;
      P.leftCols<3>() = detail::rotation_of(im.q);
      P.col(3) = im.t;
      const double x = (p.x() - 0.5 * m.width) / m.focal, y = (p.y() - 0.5 * m.height) / m.focal;
      A.row(static_cast<Eigen::Index>(2 * v)) = x * P.row(2) - P.row(0);
      A.row(static_cast<Eigen::Index>(2 * v + 1)) = y * P.row(2) - P.row(1);
    }
    const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
    const Eigen::Vector3d X = h.head<3>() / h.w();
    bool good = true;
    for (const auto& [i, k] : views) {
      const Eigen::Vector3d c = detail::rotation_of(m.images[i].q) * X + m.images[i].t;
      good = good && c.z() > 0.5 && (detail::project(m, m.images[i], X) - detail::model_pixel(m.images[i].keys[k])).norm() < 1.5;
    }
    if (good) m.tracks.push_back({X, views});
  }
  // The test images see the points whose projection lands within 1 px of one of their keys.
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    if (m.images[i].train) continue;
    const MiniatureImage& im = m.images[i];
    for (MiniatureTrack& track : m.tracks) {
      const Eigen::Vector3d c = detail::rotation_of(im.q) * track.xyz + im.t;
      if (c.z() <= 0.5) continue;
      const Eigen::Vector2d p = detail::project(m, im, track.xyz);
      double best = 1.0;
      std::size_t best_key = im.keys.size();
      for (std::size_t k = 0; k < im.keys.size(); ++k) {
        const double d = (detail::model_pixel(im.keys[k]) - p).norm();
        if (d < best) best = d, best_key = k;
      }
      if (best_key < im.keys.size()) track.views.emplace_back(i, best_key);
    }
  }
  return m;
}

namespace detail {

inline sfm::LoweKeyFile lowe_keys(const MiniatureImage& im, const std::vector<std::size_t>& which) {
  sfm::LoweKeyFile f;
  for (std::size_t k : which) {
    const cv::KeyPoint& kp = im.keys[k];
    // Lowe's orientation is the angle of the gradient in radians, counter-clockwise with y down
    // (OpenCV's angle is in degrees, clockwise); only the descriptor matters here.
    f.keys.push_back({kp.pt.y, kp.pt.x, kp.size / 2, -kp.angle * M_PI / 180.0});
    const float* d = im.descriptors.ptr<float>(static_cast<int>(k));
    for (int c = 0; c < 128; ++c) f.descriptors.push_back(static_cast<std::uint8_t>(std::lround(d[c])));
  }
  return f;
}

// Bundler's camera: R_bundler = diag(1, -1, -1) R, t likewise.
inline std::string bundler_camera(const SfmMiniature& m, const MiniatureImage& im) {
  const Eigen::Matrix3d R = Eigen::Vector3d(1, -1, -1).asDiagonal() * rotation_of(im.q);
  const Eigen::Vector3d t = Eigen::Vector3d(1, -1, -1).asDiagonal() * im.t;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.9e 0 0\n%.9e %.9e %.9e\n%.9e %.9e %.9e\n%.9e %.9e %.9e\n%.9e %.9e %.9e\n",
                m.focal, R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2), t.x(),
                t.y(), t.z());
  return buf;
}

}  // namespace detail

inline std::string dubrovnik_name(const MiniatureImage& im) {
  return std::string(im.train ? "db/" : "query/") + im.stem + ".jpg";
}

// The Dubrovnik 6K layout under `root`; the photos (JPEG, names as in the lists) under `photos`.
// The db key files are squeezed (only keys with a 3-D point), bundle.db.out's key indices
// index them; bundle.orig.out indexes the full key lists.
inline void write_dubrovnik(const SfmMiniature& m, const std::filesystem::path& root,
                            const std::filesystem::path& photos) {
  std::string db_list, query_list, orig_list;
  std::vector<std::size_t> db_index(m.images.size(), 0);
  std::size_t n_db = 0;
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const MiniatureImage& im = m.images[i];
    const std::string line = dubrovnik_name(im) + (i % 3 == 0 ? " 0 " + std::to_string(m.focal) : "") + "\n";
    (im.train ? db_list : query_list) += line;
    orig_list += line;
    if (im.train) db_index[i] = n_db++;
    write_file(photos / dubrovnik_name(im), detail::jpeg_bytes(im.bgr));
  }
  // Squeezed db keys: the keys of each db image that some track uses, in key order.
  std::vector<std::map<std::size_t, std::size_t>> squeezed(m.images.size());
  for (const MiniatureTrack& t : m.tracks) {
    for (const auto& [i, k] : t.views) {
      if (m.images[i].train) squeezed[i][k] = 0;
    }
  }
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const MiniatureImage& im = m.images[i];
    std::vector<std::size_t> which;
    if (im.train) {
      for (auto& [k, index] : squeezed[i]) {
        index = which.size();
        which.push_back(k);
      }
    } else {
      which.resize(im.keys.size());
      std::iota(which.begin(), which.end(), 0);
    }
    std::filesystem::path key = root / dubrovnik_name(im);
    key.replace_extension(".key.gz");
    write_file(key, gzip_bytes(sfm::format_lowe_keys(detail::lowe_keys(im, which))));
  }
  // Bundler observations: key position relative to the image centre, y up, from the key
  // file's own rounded numbers (Lowe prints 2 decimals).
  auto printed = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);  // as format_lowe_keys prints it
    return std::stod(b);
  };
  auto xy = [&](std::size_t i, std::size_t k) {
    const double col = printed(m.images[i].keys[k].pt.x);
    const double row = printed(m.images[i].keys[k].pt.y);
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.4f %.4f", col + 0.5 - 0.5 * m.width, 0.5 * m.height - (row + 0.5));
    return std::string(buf);
  };
  std::string orig = "# Bundle file v0.3\n" + std::to_string(m.images.size()) + " " + std::to_string(m.tracks.size()) + "\n";
  std::string db = "# Bundle file v0.3\n" + std::to_string(n_db) + " ";
  std::string db_points;
  std::size_t n_db_points = 0;
  for (const MiniatureImage& im : m.images) orig += detail::bundler_camera(m, im);
  for (const MiniatureTrack& t : m.tracks) {
    char point[128];
    std::snprintf(point, sizeof point, "%.9e %.9e %.9e\n128 128 128\n", t.xyz.x(), t.xyz.y(), t.xyz.z());
    orig += point + std::to_string(t.views.size());
    std::string db_views;
    std::size_t n_views = 0;
    for (const auto& [i, k] : t.views) {
      orig += " " + std::to_string(i) + " " + std::to_string(k) + xy(i, k);
      if (!m.images[i].train) continue;
      // The camera's index among the db cameras, the key's in the squeezed file.
      db_views += " " + std::to_string(db_index[i]) + " " + std::to_string(squeezed[i].at(k)) + xy(i, k);
      ++n_views;
    }
    orig += "\n";
    if (n_views == 0) continue;
    db_points += point + std::to_string(n_views) + db_views + "\n";
    ++n_db_points;
  }
  db += std::to_string(n_db_points) + "\n";
  for (const MiniatureImage& im : m.images) {
    if (im.train) db += detail::bundler_camera(m, im);
  }
  write_file(root / "list.db.txt", db_list);
  write_file(root / "list.query.txt", query_list);
  write_file(root / "bundle" / "list.orig.txt", orig_list);
  write_file(root / "bundle" / "bundle.orig.out", orig);
  write_file(root / "bundle" / "bundle.db.out", db + db_points);
}

// A Cambridge Landmarks scene folder: training images in seq1/, test images in seq2/ (PNG,
// as Cambridge's frames), labels as centre and q in the model frame, and reconstruction.nvm
// (NVM_V3, names ending .jpg as Cambridge's, measurements relative to the principal point).
inline void write_cambridge(const SfmMiniature& m, const std::filesystem::path& dir) {
  const char* header = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  std::string train = header, test = header;
  std::vector<std::string> names(m.images.size());
  std::size_t n_train = 0, n_test = 0;
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const MiniatureImage& im = m.images[i];
    char name[64];
    std::snprintf(name, sizeof name, "seq%d/frame%05zu.png", im.train ? 1 : 2, im.train ? ++n_train : ++n_test);
    names[i] = name;
    std::vector<unsigned char> png;
    cv::imencode(".png", im.bgr, png);
    write_file(dir / name, std::string(png.begin(), png.end()));
    const Eigen::Vector3d c = -detail::rotation_of(im.q).transpose() * im.t;
    char line[256];
    std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", name, c.x(), c.y(), c.z(), im.q[0],
                  im.q[1], im.q[2], im.q[3]);
    (im.train ? train : test) += line;
  }
  std::string nvm = "NVM_V3\n\n" + std::to_string(m.images.size()) + "\n";
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const MiniatureImage& im = m.images[i];
    const Eigen::Vector3d c = -detail::rotation_of(im.q).transpose() * im.t;
    std::string jpg = names[i];
    jpg.replace(jpg.size() - 4, 4, ".jpg");
    char line[256];
    std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f 0 0\n", jpg.c_str(), m.focal, im.q[0],
                  im.q[1], im.q[2], im.q[3], c.x(), c.y(), c.z());
    nvm += line;
  }
  nvm += "\n" + std::to_string(m.tracks.size()) + "\n";
  for (const MiniatureTrack& t : m.tracks) {
    char xyz[128];
    std::snprintf(xyz, sizeof xyz, "%.9f %.9f %.9f 128 128 128 %zu", t.xyz.x(), t.xyz.y(), t.xyz.z(), t.views.size());
    nvm += xyz;
    for (const auto& [i, k] : t.views) {
      const Eigen::Vector2d p = detail::model_pixel(m.images[i].keys[k]);
      char v[96];
      std::snprintf(v, sizeof v, " %zu %zu %.4f %.4f", i, k, p.x() - 0.5 * m.width, p.y() - 0.5 * m.height);
      nvm += v;
    }
    nvm += "\n";
  }
  write_file(dir / "dataset_train.txt", train);
  write_file(dir / "dataset_test.txt", test);
  write_file(dir / "reconstruction.nvm", nvm + "\n0\n");
}

// A 7-Scenes scene folder: `train` + `test` frames of 640 x 480 looking at a textured wall
// 2 m in front (depth 2000 mm), sequence 1 for training, 2 for testing.
inline void write_seven_scenes(const std::filesystem::path& dir, int train = 4, int test = 2) {
  cv::RNG rng(7);
  cv::Mat texture(480, 640, CV_8UC3);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 3);
  const cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(2000));
  for (int seq = 1; seq <= 2; ++seq) {
    const int n = seq == 1 ? train : test;
    for (int f = 0; f < n; ++f) {
      char base[64];
      std::snprintf(base, sizeof base, "seq-%02d/frame-%06d", seq, f);
      std::vector<unsigned char> png;
      cv::imencode(".png", texture, png);
      write_file(dir / (std::string(base) + ".color.png"), std::string(png.begin(), png.end()));
      cv::imencode(".png", depth, png);
      write_file(dir / (std::string(base) + ".depth.png"), std::string(png.begin(), png.end()));
      // Camera to world: a sideways step of 5 cm per frame, 1 cm between the sequences.
      char pose[256];
      std::snprintf(pose, sizeof pose,
                    "1.0000000e+00 0.0000000e+00 0.0000000e+00 %.7e\n0.0000000e+00 1.0000000e+00 0.0000000e+00 "
                    "0.0000000e+00\n0.0000000e+00 0.0000000e+00 1.0000000e+00 0.0000000e+00\n0.0000000e+00 "
                    "0.0000000e+00 0.0000000e+00 1.0000000e+00\n",
                    0.05 * f + 0.01 * (seq - 1));
      write_file(dir / (std::string(base) + ".pose.txt"), pose);
    }
  }
  write_file(dir / "TrainSplit.txt", "sequence1\n");
  write_file(dir / "TestSplit.txt", "sequence2\n");
}

}  // namespace geomloss::testing
