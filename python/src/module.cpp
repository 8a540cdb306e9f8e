// geomloss._geomloss: the C++ side of the Python package (python/geomloss/). Everything here
// calls the libraries below it; nothing is parsed or computed a second time:
//   read_model        sfm::open_model (COLMAP, NVM, Bundler) as numpy arrays
//   _Dataset          datasets::read_dataset + trainers::make_samples + trainers::make_batch, the
//                     code the trainer's BatchLoader builds its batches with
//   _TrainerLoader    trainers::BatchLoader itself, configured as `geomloss train` configures it
//                     (for the tests that hold the two equal)
//   export_torchscript, run_info   trainers::load_run + trainers::export_torchscript
//   ops_library_path  the libgeomloss_torch.so this module linked (its operators are registered
//                     when it loads)
// Tensors cross as numpy arrays (copied; torch.from_numpy keeps every bit), so the module needs
// no part of torch's own Python bindings. C++ exceptions become Python exceptions carrying the
// C++ message: sfm::FormatError -> geomloss.FormatError (a ValueError), std::invalid_argument ->
// ValueError, std::out_of_range -> IndexError, others -> RuntimeError.
#include <dlfcn.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <torch/types.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/open_model.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/export.h"
#include "geomloss/trainers/prediction.h"
#include "geomloss/trainers/samples.h"

namespace py = pybind11;
namespace fs = std::filesystem;
namespace tr = geomloss::trainers;

namespace {

template <typename T>
py::array_t<T> array(const std::vector<py::ssize_t>& shape, const T* data) {
  return py::array_t<T>(shape, data);  // copies
}

template <typename T>
py::array_t<T> tensor_array(const torch::Tensor& tensor) {
  const torch::Tensor t = tensor.contiguous();
  std::vector<py::ssize_t> shape(t.sizes().begin(), t.sizes().end());
  return array<T>(shape, t.data_ptr<T>());
}

// The batch as the Python side's dict of numpy arrays (keys as trainers::Batch's fields).
py::dict batch_dict(const tr::Batch& b) {
  py::dict d;
  d["images"] = tensor_array<float>(b.images);
  d["x"] = tensor_array<float>(b.x);
  d["q"] = tensor_array<float>(b.q);
  if (b.points.defined()) {
    d["points"] = tensor_array<float>(b.points);
    d["offsets"] = tensor_array<std::int64_t>(b.offsets);
    d["intrinsics"] = tensor_array<float>(b.intrinsics);
    d["image_bounds"] = tensor_array<double>(b.image_bounds);
  }
  d["indices"] = b.indices;
  d["crops"] = b.crops;
  return d;
}

py::dict read_model(const fs::path& path, const fs::path& bundler_list) {
  namespace sfm = geomloss::sfm;
  sfm::OpenModelOptions options;
  options.bundler_list = bundler_list;
  sfm::OpenedModel opened;
  {
    py::gil_scoped_release release;
    opened = sfm::open_model(path, options);
  }
  const sfm::Scene& scene = opened.scene;
  const auto signed_id = [](std::uint64_t id, std::uint64_t invalid) {
    return id == invalid ? std::int64_t{-1} : static_cast<std::int64_t>(id);
  };

  py::dict cameras;
  {
    std::vector<std::int64_t> ids, width, height;
    std::vector<std::string> models;
    py::list params;
    for (const auto& [id, c] : scene.cameras) {
      ids.push_back(id);
      models.push_back(c.model_info().name);
      width.push_back(static_cast<std::int64_t>(c.width));
      height.push_back(static_cast<std::int64_t>(c.height));
      params.append(array<double>({static_cast<py::ssize_t>(c.params.size())}, c.params.data()));
    }
    const auto n = static_cast<py::ssize_t>(ids.size());
    cameras["id"] = array<std::int64_t>({n}, ids.data());
    cameras["model"] = models;
    cameras["width"] = array<std::int64_t>({n}, width.data());
    cameras["height"] = array<std::int64_t>({n}, height.data());
    cameras["params"] = params;
  }

  py::dict images;
  {
    std::vector<std::int64_t> ids, camera_ids;
    std::vector<std::string> names;
    std::vector<double> q, t, centre;
    py::list xy, point_ids;
    for (const auto& [id, im] : scene.images) {
      ids.push_back(id);
      camera_ids.push_back(im.camera_id);
      names.push_back(im.name);
      q.insert(q.end(), im.q.begin(), im.q.end());
      t.insert(t.end(), im.t.data(), im.t.data() + 3);
      const Eigen::Vector3d c = im.centre();
      centre.insert(centre.end(), c.data(), c.data() + 3);
      std::vector<double> pixels;
      std::vector<std::int64_t> observed;
      for (const auto& p : im.points2D) {
        pixels.insert(pixels.end(), {p.xy.x(), p.xy.y()});
        observed.push_back(signed_id(p.point3D_id, sfm::kInvalidPoint3DId));
      }
      const auto k = static_cast<py::ssize_t>(observed.size());
      xy.append(array<double>({k, 2}, pixels.data()));
      point_ids.append(array<std::int64_t>({k}, observed.data()));
    }
    const auto n = static_cast<py::ssize_t>(ids.size());
    images["id"] = array<std::int64_t>({n}, ids.data());
    images["name"] = names;
    images["camera_id"] = array<std::int64_t>({n}, camera_ids.data());
    images["q"] = array<double>({n, 4}, q.data());
    images["t"] = array<double>({n, 3}, t.data());
    images["centre"] = array<double>({n, 3}, centre.data());
    images["points2D"] = xy;
    images["point3D_id"] = point_ids;
  }

  py::dict points;
  {
    std::vector<std::int64_t> ids, track;
    std::vector<double> xyz, error;
    std::vector<std::uint8_t> rgb;
    for (const auto& [id, p] : scene.points3D) {
      ids.push_back(signed_id(id, sfm::kInvalidPoint3DId));
      xyz.insert(xyz.end(), p.xyz.data(), p.xyz.data() + 3);
      rgb.insert(rgb.end(), p.rgb.begin(), p.rgb.end());
      error.push_back(p.error);
      track.push_back(static_cast<std::int64_t>(p.track.size()));
    }
    const auto n = static_cast<py::ssize_t>(ids.size());
    points["id"] = array<std::int64_t>({n}, ids.data());
    points["xyz"] = array<double>({n, 3}, xyz.data());
    points["rgb"] = array<std::uint8_t>({n, 3}, rgb.data());
    points["error"] = array<double>({n}, error.data());
    points["track_length"] = array<std::int64_t>({n}, track.data());
  }

  py::dict out;
  out["format"] = sfm::model_format_name(opened.format);
  out["cameras"] = cameras;
  out["images"] = images;
  out["points3D"] = points;
  out["unregistered"] = opened.unregistered;
  return out;
}

tr::SampleOptions sample_options(bool with_points, std::size_t points_per_image, std::uint64_t seed) {
  tr::SampleOptions so;
  so.with_points = with_points;
  so.max_points_per_image = points_per_image;
  so.seed = seed;
  return so;
}

// A split of a dataset directory prepared one image at a time (geomloss.Dataset).
class PySplit {
 public:
  PySplit(const fs::path& dir, const std::string& split, int resize, int crop, bool with_points,
          std::size_t points_per_image, std::uint64_t seed) {
    if (crop <= 0 || resize < crop) {
      throw std::invalid_argument("Dataset: resize (" + std::to_string(resize) + ") must be at least crop (" +
                                  std::to_string(crop) + "), and crop positive");
    }
    py::gil_scoped_release release;
    dataset_ = geomloss::datasets::read_dataset(dir);
    samples_ = tr::make_samples(dataset_, split, sample_options(with_points, points_per_image, seed));
    options_.resize = resize;
    options_.crop = crop;
    options_.seed = seed;
  }

  std::size_t size() const { return samples_.size(); }

  const tr::PoseSample& at(std::size_t i) const {
    if (i >= samples_.size()) {
      throw std::out_of_range("Dataset: index " + std::to_string(i) + " out of range for " +
                              std::to_string(samples_.size()) + " images");
    }
    return samples_[i];
  }

  std::pair<int, int> resized(std::size_t i) const { return tr::resized_size(at(i), options_.resize); }

  py::dict item(std::size_t i, int x0, int y0) const {
    at(i);
    tr::Batch b;
    {
      py::gil_scoped_release release;
      b = tr::make_batch(samples_, {i}, {{x0, y0}}, options_);
    }
    return batch_dict(b);
  }

  py::dict info() const {
    py::dict d;
    std::vector<std::string> names;
    std::vector<std::int64_t> ids;
    for (const auto& s : samples_) {
      names.push_back(s.name);
      ids.push_back(s.image_id);
    }
    d["names"] = names;
    d["image_ids"] = ids;
    const Eigen::Vector3d& o = dataset_.metadata.frame_offset;
    d["frame_offset"] = std::vector<double>{o.x(), o.y(), o.z()};
    d["images_dir"] = dataset_.images_path();
    d["source_format"] = geomloss::datasets::source_format_name(dataset_.metadata.source_format);
    d["units"] = dataset_.metadata.units;
    return d;
  }

 private:
  geomloss::datasets::Dataset dataset_;
  std::vector<tr::PoseSample> samples_;
  tr::LoaderOptions options_;
};

// trainers::BatchLoader with the options `geomloss train` gives it (trainers/src/training.cpp).
class PyTrainerLoader {
 public:
  PyTrainerLoader(const fs::path& dir, int batch, int resize, int crop, std::uint64_t seed, bool with_points,
                  std::size_t points_per_image, int workers) {
    py::gil_scoped_release release;
    const auto dataset = geomloss::datasets::read_dataset(dir);
    tr::LoaderOptions lo;
    lo.batch = batch;
    lo.resize = resize;
    lo.crop = crop;
    lo.random_crop = true;
    lo.shuffle = true;
    lo.seed = seed;
    lo.workers = workers;
    loader_ = std::make_unique<tr::BatchLoader>(
        tr::make_samples(dataset, "train", sample_options(with_points, points_per_image, seed)), lo);
  }
  py::dict get(std::int64_t iteration) {
    tr::Batch b;
    {
      py::gil_scoped_release release;
      b = loader_->get(iteration);
    }
    return batch_dict(b);
  }

 private:
  std::unique_ptr<tr::BatchLoader> loader_;
};

py::dict export_torchscript(const fs::path& run_or_checkpoint, const fs::path& out) {
  tr::LoadedRun run;
  {
    py::gil_scoped_release release;
    run = tr::load_run(run_or_checkpoint, "cpu");
    tr::export_torchscript(run, out);
  }
  py::dict d;
  d["checkpoint"] = run.checkpoint;
  d["settings_json"] = run.settings.to_json().dump();
  d["s_x"] = run.s_x;
  d["s_q"] = run.s_q;
  return d;
}

std::string ops_library_path() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&geomloss::torch_ops::position_loss), &info) == 0 || info.dli_fname == nullptr) {
    throw std::runtime_error("geomloss: cannot find the operator library this module linked (dladdr failed)");
  }
  return fs::canonical(info.dli_fname).string();
}

}  // namespace

PYBIND11_MODULE(_geomloss, m) {
  m.doc() = "The C++ side of the geomloss package (python/src/module.cpp); use the geomloss package instead.";
  py::register_exception<geomloss::sfm::FormatError>(m, "FormatError", PyExc_ValueError);

  m.def("read_model", &read_model, py::arg("path"), py::arg("bundler_list") = fs::path());
  m.def("export_torchscript", &export_torchscript, py::arg("run"), py::arg("out"));
  m.def("ops_library_path", &ops_library_path);

  py::class_<PySplit>(m, "_Dataset")
      .def(py::init<const fs::path&, const std::string&, int, int, bool, std::size_t, std::uint64_t>(),
           py::arg("dir"), py::arg("split"), py::arg("resize"), py::arg("crop"), py::arg("with_points"),
           py::arg("points_per_image"), py::arg("seed"))
      .def("__len__", &PySplit::size)
      .def("resized_size", &PySplit::resized, py::arg("index"))
      .def("item", &PySplit::item, py::arg("index"), py::arg("x0"), py::arg("y0"))
      .def("info", &PySplit::info);

  py::class_<PyTrainerLoader>(m, "_TrainerLoader")
      .def(py::init<const fs::path&, int, int, int, std::uint64_t, bool, std::size_t, int>(), py::arg("dir"),
           py::arg("batch"), py::arg("resize"), py::arg("crop"), py::arg("seed"), py::arg("with_points"),
           py::arg("points_per_image"), py::arg("workers") = 2)
      .def("get", &PyTrainerLoader::get, py::arg("iteration"));
}
