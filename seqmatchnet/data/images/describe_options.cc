#include "seqmatchnet/data/images/describe_options.h"

#include <cstdlib>

#include "seqmatchnet/config/fields.h"

namespace seqmatchnet {

void DescribeOptions::check(const std::string& prefix) const {
  require(method != DescribeMethod::kModel || !model.empty(), prefix, "model",
          "a TorchScript image model file (.pt) for method: model");
  require(method == DescribeMethod::kModel || model.empty(), prefix, "method",
          "model when a model is given (" + model + "), or no model for patchnorm");
  require(size.empty() || (size.size() == 2 && size[0] > 0 && size[1] > 0), prefix, "size",
          "[width, height] in pixels, both > 0 (or nothing)");
  require(patch >= 1, prefix, "patch", "a patch side >= 1 pixel, got " + std::to_string(patch));
  if (method == DescribeMethod::kPatchNorm) {
    const PatchNormGeometry g = patchnorm_geometry();
    require(g.width % g.patch == 0 && g.height % g.patch == 0, prefix, "patch",
            "a patch side that divides the size " + std::to_string(g.width) + "x" + std::to_string(g.height) + ", got " +
                std::to_string(patch));
  }
  require(mean.size() == 3, prefix, "mean", "three numbers (R, G, B)");
  require(std.size() == 3 && std[0] > 0 && std[1] > 0 && std[2] > 0, prefix, "std", "three numbers > 0 (R, G, B)");
  require(batch >= 1, prefix, "batch", "at least 1 image per batch, got " + std::to_string(batch));
  require(every_nth >= 1, prefix, "every_nth", "1 (every frame) or more, got " + std::to_string(every_nth));
}

PatchNormGeometry DescribeOptions::patchnorm_geometry() const {
  PatchNormGeometry g;
  if (size.size() == 2) {
    g.width = static_cast<int>(size[0]);
    g.height = static_cast<int>(size[1]);
  }
  g.patch = static_cast<int>(patch);
  return g;
}

ModelInputOptions DescribeOptions::model_input_options() const {
  ModelInputOptions o;
  if (size.size() == 2) {
    o.width = static_cast<int>(size[0]);
    o.height = static_cast<int>(size[1]);
  }
  for (size_t c = 0; c < 3 && c < mean.size(); ++c) o.mean[c] = static_cast<float>(mean[c]);
  for (size_t c = 0; c < 3 && c < std.size(); ++c) o.std[c] = static_cast<float>(std[c]);
  return o;
}

std::vector<int64_t> parse_image_size(const std::string& text, const std::string& what) {
  const size_t x = text.find_first_of("xX");
  char* end = nullptr;
  if (x != std::string::npos && x > 0 && x + 1 < text.size()) {
    const long w = std::strtol(text.c_str(), &end, 10);
    if (end == text.c_str() + x && w > 0) {
      const long h = std::strtol(text.c_str() + x + 1, &end, 10);
      if (*end == '\0' && h > 0) return {w, h};
    }
  }
  throw UserError(what + ": expected WIDTHxHEIGHT in pixels, e.g. 64x32, found '" + text + "'");
}

}  // namespace seqmatchnet
