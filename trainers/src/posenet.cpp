#include "geomloss/trainers/posenet.h"

#include <map>
#include <stdexcept>
#include <string>

#include <torch/nn/init.h>
#include <torch/script.h>

#include "backbones.h"

namespace geomloss::trainers {

Backbone parse_backbone(const std::string& name) {
  if (name == "googlenet") return Backbone::kGoogLeNet;
  if (name == "resnet18") return Backbone::kResNet18;
  if (name == "resnet34") return Backbone::kResNet34;
  if (name == "compact") return Backbone::kCompact;
  throw std::invalid_argument("unknown backbone '" + name +
                              "' (expected googlenet, resnet18, resnet34 or compact)");
}

std::string backbone_name(Backbone backbone) {
  switch (backbone) {
    case Backbone::kGoogLeNet: return "googlenet";
    case Backbone::kResNet18: return "resnet18";
    case Backbone::kResNet34: return "resnet34";
    case Backbone::kCompact: return "compact";
  }
  return "unknown";
}

namespace {
std::shared_ptr<FeatureExtractorImpl> make_backbone(Backbone backbone) {
  switch (backbone) {
    case Backbone::kGoogLeNet: return detail::make_googlenet();
    case Backbone::kResNet18: return detail::make_resnet(18);
    case Backbone::kResNet34: return detail::make_resnet(34);
    case Backbone::kCompact: return detail::make_compact();
  }
  throw std::invalid_argument("unknown backbone");
}
}  // namespace

PoseNetImpl::PoseNetImpl(Backbone backbone) : backbone_kind_(backbone) {
  this->backbone = register_module("backbone", make_backbone(backbone));
  pose = register_module("pose", torch::nn::Linear(this->backbone->feature_size(), 7));
  // Start at the identity rotation: q = (1, 0, 0, 0) + small, far from the |q| = 0
  // singularity of the normalisation (a random small q would put the first steps' gradients
  // through an ill-conditioned division).
  torch::NoGradGuard no_grad;
  pose->bias.zero_();
  pose->bias[3] = 1.0;
}

torch::Tensor PoseNetImpl::features(const torch::Tensor& images) {
  TORCH_CHECK(images.dim() == 4 && images.size(1) == 3,
              "PoseNet expects images [B, 3, H, W], got ", images.sizes());
  const auto input = channels_last_ ? images.contiguous(torch::MemoryFormat::ChannelsLast) : images;
  return backbone->forward(input);
}

PoseOutput PoseNetImpl::pose_from(const torch::Tensor& out) {
  auto q = out.slice(1, 3, 7);
  q = q / q.norm(2, 1, true).clamp_min(1e-12);
  return {out.slice(1, 0, 3), q};
}

PoseOutput PoseNetImpl::forward(const torch::Tensor& images) { return pose_from(pose(features(images))); }

void PoseNetImpl::place(const torch::Device& device) {
  to(device);
  channels_last_ = device.is_cpu();
  const auto format = channels_last_ ? torch::MemoryFormat::ChannelsLast : torch::MemoryFormat::Contiguous;
  torch::NoGradGuard no_grad;
  // set_data keeps each parameter's identity, so an optimiser built before still owns it. A
  // copy with explicit strides, not contiguous(format): a 1 x 1 kernel in NCHW already counts
  // as channels-last contiguous, keeps its NCHW strides, and sends GoogLeNet's many 1 x 1
  // convolutions down the slow mixed-layout path.
  for (auto& p : parameters()) {
    if (p.dim() == 4) p.set_data(torch::empty_like(p, format).copy_(p));
  }
}

std::size_t load_pretrained_backbone(PoseNetImpl& model, const std::filesystem::path& file,
                                     std::size_t* ignored_entries) {
  torch::jit::script::Module archive;
  try {
    archive = torch::jit::load(file.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a weights file written by "
                             "scripts/export_torchvision_weights.py (" + e.msg() + ")");
  }
  std::map<std::string, torch::Tensor> entries;
  for (const auto& b : archive.named_buffers(/*recurse=*/false)) {
    std::string name = b.name;
    for (std::size_t p; (p = name.find("__")) != std::string::npos;) name.replace(p, 2, ".");
    entries[name] = b.value;
  }
  std::size_t loaded = 0;
  torch::NoGradGuard no_grad;
  auto assign = [&](const std::string& name, torch::Tensor& target) {
    const auto it = entries.find(name);
    if (it == entries.end()) {
      throw std::runtime_error(file.string() + ": no entry '" + name + "' for the " +
                               backbone_name(model.backbone_kind()) + " backbone (" +
                               std::to_string(entries.size()) + " entries in the file)");
    }
    if (it->second.sizes() != target.sizes()) {
      throw std::runtime_error(file.string() + ": entry '" + name + "' has shape " +
                               c10::str(it->second.sizes()) + ", the backbone expects " +
                               c10::str(target.sizes()));
    }
    target.copy_(it->second.to(target.dtype()));
    entries.erase(it);
    ++loaded;
  };
  for (auto& p : model.backbone->named_parameters()) assign(p.key(), p.value());
  for (auto& b : model.backbone->named_buffers()) {
    // The ResNet input adaptation constants are ours, not torchvision's.
    if (b.key() == "input_scale" || b.key() == "input_shift") continue;
    assign(b.key(), b.value());
  }
  if (ignored_entries) *ignored_entries = entries.size();
  return loaded;
}

std::size_t save_backbone_weights(PoseNetImpl& model, const std::filesystem::path& file) {
  torch::jit::Module archive("__torch__.geomloss.BackboneWeights");
  std::size_t written = 0;
  auto put = [&](const std::string& name, const torch::Tensor& t) {
    std::string key = name;
    for (std::size_t p; (p = key.find('.')) != std::string::npos;) key.replace(p, 1, "__");
    archive.register_buffer(key, t.detach().to(torch::kCPU).contiguous());
    ++written;
  };
  for (const auto& p : model.backbone->named_parameters()) put(p.key(), p.value());
  for (const auto& b : model.backbone->named_buffers()) {
    if (b.key() == "input_scale" || b.key() == "input_shift") continue;
    put(b.key(), b.value());
  }
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  archive.save(file.string());
  return written;
}

}  // namespace geomloss::trainers
