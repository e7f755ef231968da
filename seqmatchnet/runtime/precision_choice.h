#pragma once
// The precision names of the config and the command line (train.precision, eval.precision,
// data.describe.precision, --precision), without LibTorch: what each means and how auto resolves
// is runtime/precision.h.

#include <array>

#include "seqmatchnet/config/choice.h"

namespace seqmatchnet {

enum class Precision { kAuto, kFp32, kBf16 };
constexpr std::array<Choice<Precision>, 3> choices(Precision) {
  return {{{Precision::kAuto, "auto"}, {Precision::kFp32, "fp32"}, {Precision::kBf16, "bf16"}}};
}

}  // namespace seqmatchnet
