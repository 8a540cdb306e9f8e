#include "geomloss/trainers/export.h"

#include <stdexcept>
#include <string>

#include <torch/csrc/jit/api/module.h>
#include <torch/csrc/jit/frontend/tracer.h>
#include <torch/types.h>

namespace geomloss::trainers {

namespace {

std::string attribute_name(const std::string& dotted) {
  std::string out;
  for (char c : dotted) {
    if (c == '.') out += "__";
    else out += c;
  }
  return out;
}

}  // namespace

void export_torchscript(LoadedRun& run, const std::filesystem::path& out) {
  PoseNetImpl& net = *run.model;
  for (const auto& p : net.parameters()) {
    if (!p.device().is_cpu()) throw std::invalid_argument("export_torchscript: the run must be loaded on the CPU");
  }
  net.eval();

  // The parameters and buffers become attributes of the TorchScript module holding the very same
  // tensors; the tracer then records each use of one as an attribute read, not as a constant.
  torch::jit::Module module(c10::QualifiedName("__torch__.geomloss.PoseNet"));
  module.register_attribute("training", c10::BoolType::get(), false);
  for (const auto& p : net.named_parameters(true)) module.register_parameter(attribute_name(p.key()), p.value(), false);
  for (const auto& b : net.named_buffers(true)) module.register_buffer(attribute_name(b.key()), b.value());
  module.register_attribute("settings_json", c10::StringType::get(), run.settings.to_json().dump());
  module.register_attribute("s_x", c10::FloatType::get(), run.s_x);
  module.register_attribute("s_q", c10::FloatType::get(), run.s_q);
  module.register_attribute("resize", c10::IntType::get(), static_cast<std::int64_t>(run.settings.resize));
  module.register_attribute("crop", c10::IntType::get(), static_cast<std::int64_t>(run.settings.crop));

  torch::NoGradGuard no_grad;
  const auto example = torch::zeros({1, 3, run.settings.crop, run.settings.crop}, torch::kFloat32);
  const auto forward = [&](torch::jit::Stack inputs) -> torch::jit::Stack {
    const PoseOutput pose = net.forward(inputs.at(0).toTensor());
    return {c10::ivalue::Tuple::create({pose.x, pose.q})};
  };
  auto traced = torch::jit::tracer::trace({example}, forward, [](const torch::autograd::Variable&) { return std::string(); },
                                          /*strict=*/true, /*force_outplace=*/false, &module);
  torch::jit::Function* method = module._ivalue()->compilation_unit()->create_function(
      c10::QualifiedName(*module.type()->name(), "forward"), traced.first->graph);
  module.type()->addMethod(method);

  try {
    module.save(out.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error(out.string() + ": cannot write the TorchScript file (" + e.what_without_backtrace() + ")");
  }
}

}  // namespace geomloss::trainers
