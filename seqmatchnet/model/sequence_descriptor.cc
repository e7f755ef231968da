#include "seqmatchnet/model/sequence_descriptor.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

SequenceDescriptorImpl::SequenceDescriptorImpl(ModelKind kind, int64_t in_dim, int64_t out_dim, int64_t kernel_size,
                                               int64_t seq_len)
    : kind_(kind), in_dim_(in_dim), out_dim_(kind == ModelKind::kSeqNet ? out_dim : in_dim),
      kernel_size_(kind == ModelKind::kSeqNet ? kernel_size : 1), seq_len_(seq_len) {
  if (kind == ModelKind::kTransform) throw std::invalid_argument("SequenceDescriptor: the transform is not one");
  if (kind == ModelKind::kSeqNet) {
    // The release's nn.Conv1d(inDims, outDims, kernel_size=w): padding 0, stride 1, bias.
    conv_ = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(in_dim, out_dim_, kernel_size_)));
  }
}

SequenceDescriptor as_sequence_descriptor(const Model& model) {
  return SequenceDescriptor(std::dynamic_pointer_cast<SequenceDescriptorImpl>(model.is_empty() ? nullptr : model.ptr()));
}

torch::Tensor delta_weights(int64_t seq_len) {
  torch::Tensor w = torch::full({seq_len}, 1.0 / (static_cast<double>(seq_len) / 2.0), torch::kFloat32);
  w.slice(0, 0, seq_len / 2).neg_();
  return w;
}

torch::Tensor SequenceDescriptorImpl::forward(const torch::Tensor& windows) {
  const int64_t length = windows.size(1);
  switch (kind_) {
    case ModelKind::kSmoothing:
      return l2_normalise(windows.mean(1));
    case ModelKind::kDelta:
      return l2_normalise(torch::einsum("bld,l->bd", {windows, delta_weights(length).to(windows.device())}));
    case ModelKind::kSeqNet:
      if (length < kernel_size_) {
        throw UserError("model.kernel_size: a SeqNet of temporal width " + std::to_string(kernel_size_) +
                        " needs windows of at least that many frames, got " + std::to_string(length));
      }
      return l2_normalise(conv_(windows.permute({0, 2, 1})).mean(-1));
    case ModelKind::kTransform:
    case ModelKind::kCnn:
    case ModelKind::kImageModel:
      break;
  }
  throw std::logic_error("SequenceDescriptor::forward: not a sequence-descriptor kind");
}

void SequenceDescriptorImpl::reset_to_identity() {
  if (!conv_) return;
  const torch::NoGradGuard no_grad;
  const torch::Tensor eye = torch::eye(out_dim_, in_dim_, conv_->weight.options()) / static_cast<double>(kernel_size_);
  conv_->weight.copy_(eye.unsqueeze(2).expand({out_dim_, in_dim_, kernel_size_}));
  conv_->bias.zero_();
}

SequenceDescriptor make_sequence_descriptor(const ModelOptions& options, int64_t in_dim, int64_t seq_len) {
  SequenceDescriptor model(options.kind, in_dim, options.out_dim > 0 ? options.out_dim : in_dim, options.kernel_size,
                           seq_len);
  if (options.init == TransformInit::kIdentity) model->reset_to_identity();
  return model;
}

torch::Tensor embed_windows(SequenceDescriptor model, const torch::Tensor& descriptors, const torch::Tensor& starts,
                               int64_t seq_len, const torch::Device& device, int64_t chunk) {
  const torch::NoGradGuard no_grad;
  const torch::Tensor cpu_starts = starts.to(torch::kCPU, torch::kLong);
  const torch::Tensor valid = cpu_starts >= 0;
  const torch::Tensor frames = window_frames(cpu_starts.clamp_min(0), seq_len);  // [N, L]
  const torch::Tensor source = descriptors.to(device);
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < frames.size(0); i += chunk) {
    const torch::Tensor rows = frames.slice(0, i, i + chunk).to(device);
    const torch::Tensor windows = source.index_select(0, rows.flatten()).view({rows.size(0), seq_len, -1});
    parts.push_back(model->forward(windows));
  }
  if (parts.empty()) return torch::zeros({0, model->out_dim()}, source.options());
  return torch::cat(parts, 0).masked_fill_(~valid.to(device).unsqueeze(1), 0.0);
}

torch::Tensor embed_single_frames(SequenceDescriptor model, const torch::Tensor& descriptors, const torch::Device& device) {
  return map_row_chunks(descriptors, 8192, [&](const torch::Tensor& rows) {
    return model->forward(rows.to(device).unsqueeze(1));
  });
}

}  // namespace seqmatchnet
