#pragma once
// Sequence-descriptor models, the comparison methods of the paper's Tables 3 and 4 (after the
// authors' SeqNet release, oravus/seqNet: seqNet.py, get_models.py). Each turns a window of L
// frame descriptors into one vector:
//
//   smoothing   mean_t x_t, then L2;
//   delta       sum_t w_t x_t with w_t = -1/(L/2) for t < floor(L/2), else +1/(L/2)
//               (L = 5: -0.4, -0.4, 0.4, 0.4, 0.4), then L2;
//   seqnet      Conv1d(D -> out_dim, kernel w, no padding) over the L frames, the mean of its
//               L - w + 1 outputs, then L2. S_L is SeqNet over windows of L; S1 is SeqNet with
//               L = 1, w = 1, an affine map of single frames that is then used with sequence
//               matching like the transform.
//
// Windows are the centred ones of data/windows.h (shifted inward at bounds), the very windows
// sequence matching compares, so the two kinds of methods see the same frames.

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/model/model.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

class SequenceDescriptorImpl : public ModelImpl {
 public:
  // kind: smoothing, delta or seqnet. seq_len: the L it is trained (or, fixed, evaluated) with;
  // out_dim and kernel_size matter for seqnet only (smoothing and delta keep D). The seqnet's
  // Conv1d has LibTorch's default init.
  SequenceDescriptorImpl(ModelKind kind, int64_t in_dim, int64_t out_dim, int64_t kernel_size, int64_t seq_len);

  // windows: [B, L, D] float -> [B, out_dim], L2-normalised rows (zero rows stay zero).
  // UserError when L < kernel_size (seqnet): there is no output position.
  torch::Tensor forward(const torch::Tensor& windows) override;

  // seqnet: every tap W_t = I / w (truncated or zero-padded when out_dim != D), bias 0, so the
  // descriptor starts as an average of the window's frames: Smoothing when w = L, triangular
  // weights when w < L (L = 5, w = 3: (1, 2, 3, 2, 1) / 9), the raw frames for S1. No-op for the
  // fixed kinds.
  void reset_to_identity();

  ModelKind kind() const override { return kind_; }
  ModelInput input() const override { return ModelInput::kWindows; }
  Matching matching() const override {
    return describes_frames() ? Matching::kSequenceMatching : Matching::kWindowDescriptors;
  }
  int64_t in_dim() const override { return in_dim_; }
  int64_t out_dim() const override { return out_dim_; }
  ModelRecord record() const override { return {kind_, in_dim_, out_dim_, kernel_size_, "", ""}; }
  int64_t kernel_size() const { return kernel_size_; }
  int64_t seq_len() const { return seq_len_; }
  // True for S1 (seqnet of L = 1): it describes single frames, and sequences are then matched by
  // sequence matching of its frame outputs, as with the transform.
  bool describes_frames() const { return kind_ == ModelKind::kSeqNet && seq_len_ == 1; }
  torch::nn::Conv1d& conv() { return conv_; }  // seqnet only (empty otherwise)

 private:
  ModelKind kind_;
  int64_t in_dim_, out_dim_, kernel_size_, seq_len_;
  torch::nn::Conv1d conv_{nullptr};
};
TORCH_MODULE(SequenceDescriptor);

// `model` as the window model it is; empty for an empty model and for per-frame models.
SequenceDescriptor as_sequence_descriptor(const Model& model);

// The delta weights for windows of L frames: [L] float, -1/(L/2) before floor(L/2), +1/(L/2) after.
torch::Tensor delta_weights(int64_t seq_len);

// Builds the model `options.kind` names (not the transform) for `in_dim`-D descriptors and
// windows of `seq_len` frames, initialised as options.init says (seqnet).
SequenceDescriptor make_sequence_descriptor(const ModelOptions& options, int64_t in_dim, int64_t seq_len);

// The descriptor of every frame's window: descriptors [N, D], starts [N] int64 window starts
// (data/windows.h; -1 = no window), windows of `seq_len` frames. Returns [N, out_dim] on `device`,
// zero rows where there is no window; in chunks, without gradients.
torch::Tensor embed_windows(SequenceDescriptor model, const torch::Tensor& descriptors, const torch::Tensor& starts,
                               int64_t seq_len, const torch::Device& device, int64_t chunk = 4096);

// S1 applied to single frames: [N, D] -> [N, out_dim] (each frame a window of one).
torch::Tensor embed_single_frames(SequenceDescriptor model, const torch::Tensor& descriptors, const torch::Device& device);

}  // namespace seqmatchnet
