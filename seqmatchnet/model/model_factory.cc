#include "seqmatchnet/model/model_factory.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

Model make_model(const ModelOptions& options, const Traversal& sample, int64_t seq_len) {
  switch (options.kind) {
    case ModelKind::kTransform:
      return make_transform(options, sample.dim());
    case ModelKind::kSmoothing:
    case ModelKind::kDelta:
    case ModelKind::kSeqNet:
      return make_sequence_descriptor(options, sample.dim(), seq_len);
    case ModelKind::kCnn:
    case ModelKind::kImageModel:
      return make_image_encoder(options, pixels_of(sample, options.kind));
  }
  throw std::logic_error("make_model: unknown model kind");
}

Model rebuild_model(const ModelRecord& record, int64_t seq_len, const std::string& what) {
  switch (record.kind) {
    case ModelKind::kTransform:
      return SeqMatchTransform(record.in_dim, record.out_dim);
    case ModelKind::kSmoothing:
    case ModelKind::kDelta:
    case ModelKind::kSeqNet:
      return SequenceDescriptor(record.kind, record.in_dim, record.out_dim, record.kernel_size, seq_len);
    case ModelKind::kCnn:
    case ModelKind::kImageModel:
      if (record.config_json.empty()) {
        throw UserError(what + ": damaged: a " + choice_name(record.kind) + " checkpoint without image_config_json");
      }
      return rebuild_image_encoder(record, what);
  }
  throw std::logic_error("rebuild_model: unknown model kind");
}

void require_model_reads(const Model& model, const std::string& model_file, const Traversal& t,
                         const std::string& data_name) {
  if (model.is_empty()) return;
  if (model->input() == ModelInput::kPixels) {
    pixels_of(t, model->kind());
  } else {
    require_input_dim(model_file, model->in_dim(), data_name, t.dim());
  }
}

}  // namespace seqmatchnet
