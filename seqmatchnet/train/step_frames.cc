#include "seqmatchnet/train/step_frames.h"

#include <memory>
#include <mutex>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>

namespace seqmatchnet {

namespace {

// What a forward pass may change besides its output: the buffers and the CPU generator.
struct ModelState {
  std::vector<torch::Tensor> buffers;
  torch::Tensor generator;
};

ModelState capture(const torch::nn::Module& model) {
  ModelState s;
  for (const torch::Tensor& b : model.buffers()) s.buffers.push_back(b.detach().clone());
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  const std::lock_guard<std::mutex> lock(gen.mutex());
  s.generator = gen.get_state();
  return s;
}

void restore(const torch::nn::Module& model, const ModelState& s) {
  const torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> buffers = model.buffers();
  for (size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(s.buffers[i]);
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  const std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(s.generator);
}

}  // namespace

torch::Tensor embed_in_micro_batches(FrameEncoder model, const torch::Tensor& inputs, int64_t frames_per_pass) {
  const int64_t k = inputs.size(0);
  if (k <= frames_per_pass) return model->forward(inputs);
  auto before = std::make_shared<std::vector<ModelState>>();
  std::vector<torch::Tensor> parts;
  torch::Tensor embedded;
  ModelState after;
  {
    const torch::NoGradGuard no_grad;
    for (int64_t i = 0; i < k; i += frames_per_pass) {
      before->push_back(capture(*model));
      parts.push_back(model->forward(inputs.slice(0, i, i + frames_per_pass)));
    }
    after = capture(*model);
    embedded = torch::cat(parts);
  }
  embedded.requires_grad_(true);
  const std::shared_ptr<FrameEncoderImpl> held = model.ptr();
  embedded.register_hook([held, inputs, frames_per_pass, before, after](const torch::Tensor& grad) {
    // The engine runs hooks with gradient recording off; the second pass must record.
    const torch::AutoGradMode record(true);
    for (size_t m = 0; m < before->size(); ++m) {
      const int64_t i = static_cast<int64_t>(m) * frames_per_pass;
      restore(*held, (*before)[m]);
      const torch::Tensor out = held->forward(inputs.slice(0, i, i + frames_per_pass));
      torch::autograd::backward({out}, {grad.slice(0, i, i + out.size(0))});
    }
    restore(*held, after);
  });
  return embedded;
}

torch::Tensor embed_step_frames(FrameEncoder model, const torch::Tensor& traversal_frames, const torch::Tensor& frames,
                                AugmentTraversal traversal, const StepFrames& step, const torch::Device& device) {
  torch::Tensor rows = traversal_frames.index_select(0, frames.to(traversal_frames.device()));
  if (model->input() == ModelInput::kDescriptors) return model->forward(rows.to(device));
  if (step.augment && step.augment->enabled()) {
    rows = augment_frames(rows, frames, *step.augment, step.seed, step.epoch, traversal);
  }
  return embed_in_micro_batches(model, rows.to(device), step.frames_per_pass);
}

}  // namespace seqmatchnet
