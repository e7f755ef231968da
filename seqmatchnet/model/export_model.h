#pragma once
// The TorchScript export of any model (model/model.h): the transform's (export.h), an image
// model's (export_image.h) or a window model's (export_sequence.h), as the model is.

#include <cstdint>
#include <string>

#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/model.h"

namespace seqmatchnet {

// Writes the export of `model` (not empty; moved to the CPU) to `path`, atomically. `seq_len`:
// the L its match() uses (window models keep the L they were built or trained for). Returns one
// line for the log saying what was written and how to use it.
std::string export_model(const Model& model, int64_t seq_len, const std::string& path,
                         const ExportProvenance& provenance = {});

}  // namespace seqmatchnet
