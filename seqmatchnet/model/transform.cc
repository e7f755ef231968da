#include "seqmatchnet/model/transform.h"

#include "seqmatchnet/runtime/precision.h"

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

SeqMatchTransformImpl::SeqMatchTransformImpl(int64_t in_dim, int64_t out_dim)
    : in_dim_(in_dim), out_dim_(out_dim) {
  linear_ = register_module("linear", torch::nn::Linear(torch::nn::LinearOptions(in_dim, out_dim).bias(true)));
}

torch::Tensor SeqMatchTransformImpl::forward(const torch::Tensor& x) {
  if (product_precision() != Precision::kBf16 || x.scalar_type() != torch::kFloat32) return l2_normalise(linear_(x));
  // bf16 operands of the product (forward, and through autograd the backward's two products too),
  // a float32 result; the bias, the norm and the parameters' gradients stay float32.
  const torch::Tensor y = torch::matmul(x.to(torch::kBFloat16), linear_->weight.to(torch::kBFloat16).t());
  return l2_normalise(y.to(torch::kFloat32) + linear_->bias);
}

void SeqMatchTransformImpl::reset_to_identity() {
  const torch::NoGradGuard no_grad;
  linear_->weight.copy_(torch::eye(out_dim_, in_dim_, linear_->weight.options()));
  linear_->bias.zero_();
}

SeqMatchTransform make_transform(const ModelOptions& options, int64_t in_dim) {
  SeqMatchTransform model(in_dim, options.out_dim > 0 ? options.out_dim : in_dim);
  if (options.init == TransformInit::kIdentity) model->reset_to_identity();
  return model;
}

void require_input_dim(const std::string& model_file, int64_t model_dim, const std::string& data_name, int64_t data_dim) {
  if (model_dim != data_dim) {
    throw UserError(model_file + ": model is for " + std::to_string(model_dim) + "-D descriptors, " + data_name + " is " +
                    std::to_string(data_dim) + "-D");
  }
}

torch::Tensor l2_normalise(const torch::Tensor& x) {
  // eps keeps all-zero rows at zero instead of NaN.
  return torch::nn::functional::normalize(x, torch::nn::functional::NormalizeFuncOptions().p(2).dim(-1).eps(1e-12));
}

torch::Tensor& l2_normalise_(torch::Tensor& x) {
  const torch::NoGradGuard no_grad;
  // As torch::nn::functional::normalize computes it: x / max(||x||, eps).
  return x.div_(x.norm(2, -1, /*keepdim=*/true).clamp_min_(1e-12));
}

torch::Tensor map_row_chunks(const torch::Tensor& x, int64_t chunk,
                             const std::function<torch::Tensor(const torch::Tensor&)>& transform) {
  const torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < x.size(0); i += chunk) parts.push_back(transform(x.slice(0, i, i + chunk)));
  // cat always copies; one chunk (up to 8192 frames by default) is already the result.
  return parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
}

}  // namespace seqmatchnet
