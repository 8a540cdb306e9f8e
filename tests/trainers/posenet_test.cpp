// PoseNet (trainers/posenet.h): shapes, the unit quaternion, parameter counts of the
// torchvision layouts, and the backbones' features against torchvision itself (run through
// /usr/bin/python3 with python3-torchvision) after loading its weights with --pretrained.
#include <cstdlib>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/script.h>

#include "geomloss/testing/scenes.h"
#include "geomloss/trainers/posenet.h"

namespace geomloss::trainers {
namespace {

using geomloss::testing::TempDir;

std::int64_t count_parameters(torch::nn::Module& m) {
  std::int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

torch::Tensor fixed_input() {
  return torch::sin(torch::arange(2 * 3 * 64 * 64, torch::kFloat32) * 0.37).reshape({2, 3, 64, 64});
}

class EveryBackbone : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryBackbone, SevenOutputsWithAUnitQuaternion) {
  torch::manual_seed(1);
  PoseNet net(parse_backbone(GetParam()));
  net->train();
  const PoseOutput out = net->forward(fixed_input());
  ASSERT_EQ(out.x.sizes(), (std::vector<int64_t>{2, 3}));
  ASSERT_EQ(out.q.sizes(), (std::vector<int64_t>{2, 4}));
  EXPECT_TRUE(torch::allclose(out.q.norm(2, 1), torch::ones({2}), 1e-5, 1e-6));
  EXPECT_EQ(net->pose->weight.size(1), net->feature_size());
  // The pose layer starts at the identity rotation (bias w = 1).
  EXPECT_FLOAT_EQ(net->pose->bias[3].item<float>(), 1.0f);
  // Gradients reach the first layer.
  (out.x.sum() + out.q.sum()).backward();
  const auto first = net->backbone->parameters().front();
  ASSERT_TRUE(first.grad().defined());
  EXPECT_GT(first.grad().abs().sum().item<double>(), 0.0);
}
INSTANTIATE_TEST_SUITE_P(Backbones, EveryBackbone, ::testing::Values("googlenet", "resnet18", "resnet34", "compact"));

// place(cpu) switches the convolutions to channels-last: the same poses and gradients as the
// default layout (a twin with the same weights) up to rounding, the parameters still the
// optimiser's tensors.
TEST_P(EveryBackbone, ChannelsLastOnTheCpuGivesTheSamePosesAndGradients) {
  torch::manual_seed(3);
  PoseNet plain(parse_backbone(GetParam()));
  torch::manual_seed(3);
  PoseNet placed(parse_backbone(GetParam()));
  const auto before = placed->parameters();
  placed->place(torch::kCPU);
  EXPECT_TRUE(placed->channels_last());
  bool some_conv = false;
  const auto after = placed->parameters();
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_TRUE(after[i].is_same(before[i])) << "parameter " << i << " was replaced, not relaid";
    if (after[i].dim() == 4) {
      some_conv = true;
      // Channels-last strides (channel stride 1), also for 1 x 1 kernels, where NCHW strides
      // would pass is_contiguous(ChannelsLast).
      EXPECT_EQ(after[i].stride(1), 1) << "parameter " << i << " " << after[i].sizes();
      EXPECT_EQ(after[i].stride(3), after[i].size(1)) << "parameter " << i << " " << after[i].sizes();
    }
  }
  EXPECT_TRUE(some_conv);
  plain->train();
  placed->train();
  // The same dropout mask (GoogLeNet's 0.2) on both; float32 rounding through 34 layers of
  // batch-2 batch norm is the only difference.
  torch::manual_seed(4);
  const PoseOutput a = plain->forward(fixed_input());
  torch::manual_seed(4);
  const PoseOutput b = placed->forward(fixed_input());
  EXPECT_TRUE(torch::allclose(a.x, b.x, 1e-3, 1e-4)) << a.x << b.x;
  EXPECT_TRUE(torch::allclose(a.q, b.q, 1e-3, 1e-4)) << a.q << b.q;
  // Gradients in eval mode: batch-2 batch norm in train mode makes float32 gradients
  // ill-conditioned in either layout (GoogLeNet's at 64 x 64 are off by 100 % from float64's
  // even in NCHW); fixed statistics keep the comparison about the layout. Truth: the same
  // network in float64 (NCHW); channels-last must be about as close to it as NCHW float32.
  torch::manual_seed(3);
  PoseNet truth(parse_backbone(GetParam()));
  truth->to(torch::kFloat64);
  for (PoseNet* net : {&plain, &placed, &truth}) {
    (*net)->eval();
    const auto input = (*net)->pose->weight.dtype() == torch::kFloat64 ? fixed_input().to(torch::kFloat64) : fixed_input();
    const PoseOutput out = (*net)->forward(input);
    (out.x.sum() + out.q.sum()).backward();
  }
  const auto pa = plain->parameters(), pb = placed->parameters(), pt = truth->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const auto g = pt[i].grad();
    const double scale = g.abs().max().item<double>() + 1e-12;
    const double nchw = (pa[i].grad().to(torch::kFloat64) - g).abs().max().item<double>() / scale;
    const double nhwc = (pb[i].grad().to(torch::kFloat64) - g).abs().max().item<double>() / scale;
    EXPECT_LE(nhwc, 3 * nchw + 1e-4) << "parameter " << i << ": relative error " << nhwc << " channels-last, "
                                     << nchw << " NCHW";
  }
}

TEST(PoseNet, BackboneParameterCountsMatchTorchvision) {
  // torchvision's totals (googlenet 6,624,904; resnet18 11,689,512; resnet34 21,797,672)
  // minus their 1000-class classifiers (1024 * 1000 + 1000, 512 * 1000 + 1000).
  PoseNet g(Backbone::kGoogLeNet), r18(Backbone::kResNet18), r34(Backbone::kResNet34);
  EXPECT_EQ(count_parameters(*g->backbone), 6624904 - 1025000);
  EXPECT_EQ(count_parameters(*r18->backbone), 11689512 - 513000);
  EXPECT_EQ(count_parameters(*r34->backbone), 21797672 - 513000);
  EXPECT_EQ(g->feature_size(), 1024);
  EXPECT_EQ(r18->feature_size(), 512);
}

TEST(PoseNet, ParseBackbone) {
  EXPECT_EQ(parse_backbone("resnet34"), Backbone::kResNet34);
  EXPECT_EQ(backbone_name(parse_backbone("compact")), "compact");
  EXPECT_THROW(parse_backbone("vgg16"), std::invalid_argument);
}

class TorchvisionFeatures : public ::testing::TestWithParam<std::string> {};

TEST_P(TorchvisionFeatures, PretrainedWeightsGiveTorchvisionsFeatures) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not found";
  TempDir tmp("posenet_tv");
  const auto weights = tmp.path() / "weights.pt";
  const auto features = tmp.path() / "features.pt";
  const std::string cmd = "/usr/bin/python3 " GEOMLOSS_SOURCE_DIR "/tests/trainers/torchvision_features.py " +
                          GetParam() + " " + weights.string() + " " + features.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  PoseNet net(parse_backbone(GetParam()));
  std::size_t ignored = 0;
  const std::size_t loaded = load_pretrained_backbone(*net, weights, &ignored);
  EXPECT_EQ(loaded, net->backbone->parameters().size() + net->backbone->buffers().size() -
                        (GetParam() == "googlenet" ? 0 : 2));  // ResNet's own input constants
  EXPECT_EQ(ignored, 2u) << "fc.weight and fc.bias";
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor ours = net->backbone->forward(fixed_input());
  torch::jit::script::Module expected = torch::jit::load(features.string());
  const torch::Tensor theirs = expected.attr("features").toTensor();
  ASSERT_EQ(ours.sizes(), theirs.sizes());
  EXPECT_TRUE(torch::allclose(ours, theirs, 1e-4, 1e-5))
      << "max difference " << (ours - theirs).abs().max().item<double>();
  EXPECT_GT(theirs.abs().max().item<double>(), 1e-3) << "features must not be trivially zero";
}
INSTANTIATE_TEST_SUITE_P(Backbones, TorchvisionFeatures, ::testing::Values("googlenet", "resnet18", "resnet34"));

TEST(PoseNet, PretrainedFileErrorsNameTheFile) {
  TempDir tmp("posenet_bad");
  PoseNet net(Backbone::kResNet18);
  const auto junk = tmp.path() / "junk.pt";
  std::ofstream(junk) << "not a weights file";
  try {
    load_pretrained_backbone(*net, junk);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("junk.pt"));
  }
  // A GoogLeNet file for a ResNet: the first missing entry is named.
  const auto g = tmp.path() / "g.pt";
  const std::string cmd = "/usr/bin/python3 " GEOMLOSS_SOURCE_DIR "/scripts/export_torchvision_weights.py --arch googlenet --out " +
                          g.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  try {
    load_pretrained_backbone(*net, g);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no entry"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("resnet18"));
  }
}

}  // namespace
}  // namespace geomloss::trainers
