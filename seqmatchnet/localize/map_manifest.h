#pragma once
// What a map bundle says about itself: MAP/manifest.json, read before anything else of the map
// (map_bundle.h has the folder's files). No LibTorch: the ROS node and tools read it cheaply.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

// The model that embedded the map's frames, stored in the bundle as model.pt (a seqmatchnet
// TorchScript export); none = the raw descriptors, L2-normalised.
enum class MapModelKind { kNone, kTransform, kCnn, kImageModel };
constexpr std::array<Choice<MapModelKind>, 4> choices(MapModelKind) {
  return {{{MapModelKind::kNone, "none"},
           {MapModelKind::kTransform, "transform"},
           {MapModelKind::kCnn, "cnn"},
           {MapModelKind::kImageModel, "image_model"}}};
}

// What one frame is before the model: how a camera image becomes the model's input.
enum class MapInputKind {
  kPatchnorm,    // the built-in patch-normalised thumbnail (data/images/frame_features.h), then the
                 // transform (or nothing)
  kPixels,       // 8-bit thumbnails [H, W, C] as an image model was trained on (thumbnail_pixels)
  kDescriptors,  // descriptors made elsewhere (`map --descriptors`): images cannot be embedded
};
constexpr std::array<Choice<MapInputKind>, 3> choices(MapInputKind) {
  return {{{MapInputKind::kPatchnorm, "patchnorm"}, {MapInputKind::kPixels, "pixels"}, {MapInputKind::kDescriptors, "descriptors"}}};
}

struct MapInput {
  MapInputKind kind = MapInputKind::kPatchnorm;
  int64_t width = 64, height = 32;  // patchnorm and pixels: the size images are resized to
  int64_t patch = 8;                // patchnorm: patch side in pixels
  int64_t channels = 1;             // pixels: 1 grey, 3 RGB
  int64_t dim = 0;                  // values per frame the model (or, without one, the map) takes
};

// The threshold that calibration (calibration.h) found for one search mode.
struct MapCalibration {
  bool calibrated = false;
  double target_precision = 0;  // what was asked for
  double threshold = -1;        // accept confidence <= threshold; negative: no threshold reached the target
  double precision = 0;         // what the calibration drive gave at that threshold
  double recall = 0;            // correct accepted / calibration frames with a true match
  int64_t frames = 0;           // calibration frames localised
  int64_t with_true_match = 0;  // of them, frames with a map frame within the radius
  int64_t accepted = 0;         // of them, frames accepted at the threshold
  std::string query;            // the calibration drive (its folder, as given)
  std::string query_sha256;     // SHA-256 of its images.txt and positions (provenance)
  // The precision-recall curve of the drive's confidences (at most 200 points), for the report.
  std::vector<double> curve_precision, curve_recall, curve_threshold;
};

struct MapManifest {
  static constexpr int64_t kFormatVersion = 1;
  int64_t format_version = kFormatVersion;
  MapModelKind model = MapModelKind::kNone;
  std::string model_sha256;     // of model.pt ("" without a model)
  MapInput input;
  int64_t dim = 0;              // D' of descriptors.npy: the embedded frames
  int64_t seq_len = 5;          // L, frames per trailing window
  std::vector<double> velocities = {1.0};  // map frames per query frame tried (match/velocity.h)
  int64_t frames = 0;
  int64_t position_dims = 2;    // columns of positions.npy: 1 (e.g. a frame index) or 2 (x, y)
  int utm_zone = 0;             // 1-60 when positions are UTM; 0 unknown (no lat / lon)
  bool north = true;            // hemisphere of the zone
  bool has_timestamps = false;  // timestamps.npy exists
  double radius = 10;           // localisation radius, position units: correct-match test and confidence
  Precision embedding_precision = Precision::kFp32;  // the model's when the map's frames were embedded
  MapCalibration track, global;  // per search mode
  nlohmann::json provenance;    // {"seqmatchnet_version", "git_commit", "command_line", "created",
                                //  "reference": {"source", "sha256": {file: digest}}, "model": {...}}
  std::map<std::string, std::string> files;  // every other file of the bundle -> its SHA-256

  const MapCalibration& calibration(bool tracking) const { return tracking ? track : global; }
  bool has_latlon() const { return utm_zone != 0; }

  nlohmann::json to_json() const;
  // UserError("<where>: <key>: expected ...") for a missing or mistyped key, or another format
  // version than this build reads.
  static MapManifest from_json(const nlohmann::json& j, const std::string& where);
};

}  // namespace seqmatchnet
