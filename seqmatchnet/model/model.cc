#include "seqmatchnet/model/model.h"

namespace seqmatchnet {

std::string model_name(const Model& model) {
  return model.is_empty() ? "raw descriptors" : choice_name(model->kind());
}

}  // namespace seqmatchnet
