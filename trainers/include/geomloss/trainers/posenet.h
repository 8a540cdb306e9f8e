// PoseNet (paper 3.1): an ImageNet-style classification backbone with its classifier removed,
// one fully connected layer to 7 numbers (x, y, z, qw, qx, qy, qz) and the quaternion
// normalised to unit length.
//
// Backbones: GoogLeNet (torchvision's Inception v1: batch norm after every convolution and 3x3
// kernels in its "5x5" branch, unlike the paper's GoogLeNet of 2014, which has neither), ResNet-18 and -34 (module names and
// shapes as torchvision's, so torchvision's ImageNet weights load with --pretrained, see
// docs/training.md), and a compact 5-layer CNN fast enough to train on two CPU cores.
// Inputs are RGB images scaled to [-1, 1], shape [B, 3, H, W], any H, W >= 32.
#pragma once

#include <filesystem>
#include <string>

#include <memory>

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

namespace geomloss::trainers {

enum class Backbone { kGoogLeNet, kResNet18, kResNet34, kCompact };

// "googlenet", "resnet18", "resnet34", "compact"; std::invalid_argument otherwise.
Backbone parse_backbone(const std::string& name);
std::string backbone_name(Backbone backbone);

// A backbone: images [B, 3, H, W] in [-1, 1] -> features [B, feature_size()].
class FeatureExtractorImpl : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const torch::Tensor& images) = 0;
  virtual int64_t feature_size() const = 0;
};

struct PoseOutput {
  torch::Tensor x;  // [B, 3] camera centre in the dataset's centred label frame
  torch::Tensor q;  // [B, 4] unit quaternion w, x, y, z (world to camera)
};

class PoseNetImpl : public torch::nn::Module {
 public:
  explicit PoseNetImpl(Backbone backbone);

  // images on the model's device; converted to the layout place() chose.
  PoseOutput forward(const torch::Tensor& images);
  // The backbone's feature vectors [B, feature_size()] (what forward() hands to `pose`).
  torch::Tensor features(const torch::Tensor& images);
  // The pose a 7-output layer regresses from features: x, and q normalised to unit length.
  static PoseOutput pose_from(const torch::Tensor& out7);

  // Moves the model to `device` and picks the memory layout its convolutions run fastest in:
  // channels-last (NHWC) on the CPU, where LibTorch's oneDNN convolutions take about half the
  // time they take on NCHW tensors for these networks (bench/train_step_bench), the default
  // layout elsewhere. Use it instead of to(device); outputs are the same up to rounding.
  void place(const torch::Device& device);
  bool channels_last() const { return channels_last_; }

  Backbone backbone_kind() const { return backbone_kind_; }
  // Width of the feature vector the backbone hands to the pose layer.
  int64_t feature_size() const { return backbone->feature_size(); }

  std::shared_ptr<FeatureExtractorImpl> backbone;  // registered as "backbone"
  torch::nn::Linear pose{nullptr};  // registered as "pose": feature_size -> 7

 private:
  Backbone backbone_kind_;
  bool channels_last_ = false;
};
TORCH_MODULE(PoseNet);

// Loads backbone weights from a file written by scripts/export_torchvision_weights.py: a
// TorchScript module whose buffers are the torchvision state_dict entries (dots written as
// "__"). Every parameter and buffer of the backbone must be present with the same shape;
// extra entries (the ImageNet classifier "fc.*", GoogLeNet's aux heads) are ignored and
// counted. Throws std::runtime_error naming the file and the first missing or mismatched
// entry. Returns the number of tensors loaded.
std::size_t load_pretrained_backbone(PoseNetImpl& model, const std::filesystem::path& file,
                                     std::size_t* ignored_entries = nullptr);

// Writes the backbone's parameters and buffers in the format load_pretrained_backbone reads
// (`geomloss pretrain` uses it). Returns the number of tensors written.
std::size_t save_backbone_weights(PoseNetImpl& model, const std::filesystem::path& file);

}  // namespace geomloss::trainers
