#pragma once
// The learnt transform of paper Eq. 1: X' = W X + B, then L2 normalisation.

#include <functional>
#include <string>

#include <torch/torch.h>

#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/model_options.h"

namespace seqmatchnet {

class SeqMatchTransformImpl : public FrameEncoderImpl {
 public:
  // in_dim: descriptor dimension D; out_dim: resolved output dimension (> 0).
  SeqMatchTransformImpl(int64_t in_dim, int64_t out_dim);

  // x: [..., D] float -> [..., out_dim], L2-normalised along the last axis (zero rows stay zero).
  // The product runs in this thread's product precision (runtime/precision.h).
  torch::Tensor forward(const torch::Tensor& x) override;
  ModelKind kind() const override { return ModelKind::kTransform; }
  ModelRecord record() const override { return {ModelKind::kTransform, in_dim_, out_dim_, 1, "", ""}; }

  // W = I (truncated or zero-padded when out_dim != D), B = 0.
  void reset_to_identity();

  int64_t in_dim() const override { return in_dim_; }
  int64_t out_dim() const override { return out_dim_; }
  torch::nn::Linear& linear() { return linear_; }

 private:
  int64_t in_dim_;
  int64_t out_dim_;
  torch::nn::Linear linear_{nullptr};
};
TORCH_MODULE(SeqMatchTransform);

// Builds the transform for descriptors of dimension `in_dim`, initialised as `options.init` says.
SeqMatchTransform make_transform(const ModelOptions& options, int64_t in_dim);

// Throws UserError("<model_file>: model is for <model_dim>-D descriptors, <data_name> is <data_dim>-D")
// unless the dimensions agree: a transform only applies to descriptors of the kind it was trained on.
void require_input_dim(const std::string& model_file, int64_t model_dim, const std::string& data_name, int64_t data_dim);

// L2-normalises rows of x [..., D] (the raw-descriptor baseline uses this without a transform).
torch::Tensor l2_normalise(const torch::Tensor& x);

// The same values in place, for descriptors nothing reads afterwards: saves the copy (131 MB for
// 8000 x 4096 frames) and the first-touch page faults of its fresh memory. Returns x.
torch::Tensor& l2_normalise_(torch::Tensor& x);

// Applies `transform` to rows of x [N, D] in chunks of `chunk` rows, without gradients, and
// concatenates the results (one chunk's result is returned as it is, not copied): bounds the
// memory of intermediate activations for long traversals.
torch::Tensor map_row_chunks(const torch::Tensor& x, int64_t chunk,
                             const std::function<torch::Tensor(const torch::Tensor&)>& transform);

}  // namespace seqmatchnet
