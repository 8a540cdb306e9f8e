#include "backbones.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <torch/nn/functional/pooling.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/pooling.h>

namespace geomloss::trainers::detail {
namespace {

namespace nn = torch::nn;

nn::Conv2d conv(int64_t in, int64_t out, int64_t kernel, int64_t stride = 1, int64_t padding = 0,
                bool bias = false) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, kernel).stride(stride).padding(padding).bias(bias));
}

// torchvision's BasicConv2d: conv (no bias), BN (eps 1e-3), ReLU. Names: conv, bn. The ReLUs
// here and below run in place on batch-norm outputs, as torchvision's: batch norm's backward
// needs its input, not its output, and one activation buffer less per layer is memory traffic
// saved.
class ConvBnImpl : public nn::Module {
 public:
  ConvBnImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride = 1, int64_t padding = 0)
      : conv_(register_module("conv", conv(in, out, kernel, stride, padding))),
        bn_(register_module("bn", nn::BatchNorm2d(nn::BatchNorm2dOptions(out).eps(1e-3)))) {}
  torch::Tensor forward(const torch::Tensor& x) { return bn_(conv_(x)).relu_(); }

 private:
  nn::Conv2d conv_;
  nn::BatchNorm2d bn_;
};
TORCH_MODULE(ConvBn);

// torchvision's Inception block: four branches concatenated on channels. branch3's "5x5"
// convolution is 3x3 in torchvision (kept for weight compatibility), so it is here too.
class InceptionImpl : public nn::Module {
 public:
  InceptionImpl(int64_t in, int64_t ch1x1, int64_t ch3x3red, int64_t ch3x3, int64_t ch5x5red,
                int64_t ch5x5, int64_t pool_proj) {
    branch1_ = register_module("branch1", ConvBn(in, ch1x1, 1));
    branch2_ = register_module("branch2", nn::Sequential(ConvBn(in, ch3x3red, 1),
                                                         ConvBn(ch3x3red, ch3x3, 3, 1, 1)));
    branch3_ = register_module("branch3", nn::Sequential(ConvBn(in, ch5x5red, 1),
                                                         ConvBn(ch5x5red, ch5x5, 3, 1, 1)));
    branch4_ = register_module(
        "branch4",
        nn::Sequential(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(1).padding(1).ceil_mode(true)),
                       ConvBn(in, pool_proj, 1)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return torch::cat({branch1_(x), branch2_->forward(x), branch3_->forward(x), branch4_->forward(x)}, 1);
  }

 private:
  ConvBn branch1_{nullptr};
  nn::Sequential branch2_{nullptr}, branch3_{nullptr}, branch4_{nullptr};
};
TORCH_MODULE(Inception);

nn::MaxPool2d ceil_max_pool(int64_t kernel, int64_t stride) {
  return nn::MaxPool2d(nn::MaxPool2dOptions(kernel).stride(stride).ceil_mode(true));
}

class GoogLeNetImpl : public FeatureExtractorImpl {
 public:
  GoogLeNetImpl() {
    conv1_ = register_module("conv1", ConvBn(3, 64, 7, 2, 3));
    conv2_ = register_module("conv2", ConvBn(64, 64, 1));
    conv3_ = register_module("conv3", ConvBn(64, 192, 3, 1, 1));
    const struct {
      const char* name;
      int64_t c[7];
    } blocks[] = {{"inception3a", {192, 64, 96, 128, 16, 32, 32}},
                  {"inception3b", {256, 128, 128, 192, 32, 96, 64}},
                  {"inception4a", {480, 192, 96, 208, 16, 48, 64}},
                  {"inception4b", {512, 160, 112, 224, 24, 64, 64}},
                  {"inception4c", {512, 128, 128, 256, 24, 64, 64}},
                  {"inception4d", {512, 112, 144, 288, 32, 64, 64}},
                  {"inception4e", {528, 256, 160, 320, 32, 128, 128}},
                  {"inception5a", {832, 256, 160, 320, 32, 128, 128}},
                  {"inception5b", {832, 384, 192, 384, 48, 128, 128}}};
    for (const auto& b : blocks) {
      inception_.push_back(register_module(
          b.name, Inception(b.c[0], b.c[1], b.c[2], b.c[3], b.c[4], b.c[5], b.c[6])));
    }
    dropout_ = register_module("dropout", nn::Dropout(0.2));
  }

  torch::Tensor forward(const torch::Tensor& images) override {
    auto x = pool3_(conv1_(images));           // maxpool1
    x = pool3_(conv3_(conv2_(x)));             // maxpool2
    x = inception_[1](inception_[0](x));       // 3a, 3b
    x = pool3_(x);                             // maxpool3
    for (int i = 2; i <= 6; ++i) x = inception_[i](x);  // 4a-4e
    x = pool2_(x);                             // maxpool4
    x = inception_[8](inception_[7](x));       // 5a, 5b
    x = torch::adaptive_avg_pool2d(x, {1, 1}).flatten(1);
    return dropout_(x);
  }
  int64_t feature_size() const override { return 1024; }

 private:
  ConvBn conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
  std::vector<Inception> inception_;
  nn::MaxPool2d pool3_ = ceil_max_pool(3, 2);
  nn::MaxPool2d pool2_ = ceil_max_pool(2, 2);
  nn::Dropout dropout_{nullptr};
};

// torchvision's BasicBlock: names conv1, bn1, conv2, bn2, downsample (0: 1x1 conv, 1: BN).
class BasicBlockImpl : public nn::Module {
 public:
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride) {
    conv1_ = register_module("conv1", conv(in, out, 3, stride, 1));
    bn1_ = register_module("bn1", nn::BatchNorm2d(out));
    conv2_ = register_module("conv2", conv(out, out, 3, 1, 1));
    bn2_ = register_module("bn2", nn::BatchNorm2d(out));
    if (stride != 1 || in != out) {
      downsample_ = register_module("downsample",
                                    nn::Sequential(conv(in, out, 1, stride), nn::BatchNorm2d(out)));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    auto y = bn2_(conv2_(bn1_(conv1_(x)).relu_()));
    return (y + (downsample_ ? downsample_->forward(x) : x)).relu_();
  }

 private:
  nn::Conv2d conv1_{nullptr}, conv2_{nullptr};
  nn::BatchNorm2d bn1_{nullptr}, bn2_{nullptr};
  nn::Sequential downsample_{nullptr};
};
TORCH_MODULE(BasicBlock);

class ResNetImpl : public FeatureExtractorImpl {
 public:
  explicit ResNetImpl(const std::vector<int>& blocks_per_layer) {
    conv1_ = register_module("conv1", conv(3, 64, 7, 2, 3));
    bn1_ = register_module("bn1", nn::BatchNorm2d(64));
    int64_t in = 64;
    for (int layer = 0; layer < 4; ++layer) {
      const int64_t out = 64 << layer;
      nn::Sequential seq;
      for (int b = 0; b < blocks_per_layer[layer]; ++b) {
        seq->push_back(BasicBlock(in, out, (b == 0 && layer > 0) ? 2 : 1));
        in = out;
      }
      layers_.push_back(register_module("layer" + std::to_string(layer + 1), seq));
    }
    // [-1, 1] -> ImageNet normalisation: ((x + 1) / 2 - mean) / std, per channel.
    input_scale_ = register_buffer("input_scale", torch::tensor({0.5 / 0.229, 0.5 / 0.224, 0.5 / 0.225}).view({1, 3, 1, 1}));
    input_shift_ = register_buffer("input_shift", torch::tensor({(0.5 - 0.485) / 0.229, (0.5 - 0.456) / 0.224,
                                                  (0.5 - 0.406) / 0.225}).view({1, 3, 1, 1}));
  }

  torch::Tensor forward(const torch::Tensor& images) override {
    auto x = images * input_scale_ + input_shift_;
    x = bn1_(conv1_(x)).relu_();
    x = torch::max_pool2d(x, 3, 2, 1);
    for (auto& layer : layers_) x = layer->forward(x);
    return torch::adaptive_avg_pool2d(x, {1, 1}).flatten(1);
  }
  int64_t feature_size() const override { return 512; }

 private:
  nn::Conv2d conv1_{nullptr};
  nn::BatchNorm2d bn1_{nullptr};
  std::vector<nn::Sequential> layers_;
  torch::Tensor input_scale_, input_shift_;
};

class CompactImpl : public FeatureExtractorImpl {
 public:
  CompactImpl() {
    const int64_t channels[] = {3, 24, 48, 96, 192, 256};
    for (int i = 0; i < 5; ++i) {
      layers_->push_back(conv(channels[i], channels[i + 1], 3, 2, 1));
      layers_->push_back(nn::BatchNorm2d(channels[i + 1]));
      layers_->push_back(nn::ReLU(nn::ReLUOptions().inplace(true)));
    }
    register_module("layers", layers_);
  }
  torch::Tensor forward(const torch::Tensor& images) override {
    return torch::adaptive_avg_pool2d(layers_->forward(images), {4, 4}).flatten(1);
  }
  int64_t feature_size() const override { return 256 * 16; }

 private:
  nn::Sequential layers_;
};

}  // namespace

std::shared_ptr<FeatureExtractorImpl> make_googlenet() { return std::make_shared<GoogLeNetImpl>(); }

std::shared_ptr<FeatureExtractorImpl> make_resnet(int depth) {
  if (depth == 18) return std::make_shared<ResNetImpl>(std::vector<int>{2, 2, 2, 2});
  if (depth == 34) return std::make_shared<ResNetImpl>(std::vector<int>{3, 4, 6, 3});
  throw std::invalid_argument("ResNet depth must be 18 or 34, got " + std::to_string(depth));
}

std::shared_ptr<FeatureExtractorImpl> make_compact() { return std::make_shared<CompactImpl>(); }

}  // namespace geomloss::trainers::detail
