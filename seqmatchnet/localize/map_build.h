#pragma once
// `seqmatchnet map`: a map bundle (map_bundle.h) from a drive, with its model, optionally
// calibrated on a second drive (calibration.h).
//
//   reference  a traversal folder (data/route/traversal_folder.h: images, UTM or local positions,
//              sequence bounds, timestamps), its images described as the model wants them; or
//              descriptors made elsewhere with their positions ([N, 1] or [N, 2]) and names.
//   model      none (raw descriptors, L2-normalised), an export (--model), or a training checkpoint
//              (exported into the bundle here). The bundle's model.pt embeds the map's frames, so
//              a query embedded by the same file lands in the same space.
//
// The frames are embedded in memory: a map needs about twice its descriptors' size while it is
// built (the described frames and the embedded ones).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_manifest.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

struct LoadedCheckpoint;  // model/checkpoint.h

// Where a map's frames come from: a traversal folder, or files of descriptors made elsewhere.
struct MapSource {
  std::string traversal;    // a traversal folder ("" = the files below)
  std::string descriptors;  // [N, D] float (.npy or file.h5:/dataset)
  std::string positions;    // [N, 1] or [N, 2] position units (metres, or a frame index)
  std::string names;        // optional, one name per line (default: the row number)
  std::string seq_bounds;   // optional [N, 2] int64 [start, end) (default: one sequence)
  std::string timestamps;   // optional [N, 1] seconds
  bool given() const { return !traversal.empty() || !descriptors.empty(); }
  // "--reference: give a traversal folder or --descriptors with --positions, not both" etc.
  void check(const std::string& what) const;
};

// The model to store: an export file, or a checkpoint loaded by the caller (with the provenance
// its export carries, experiment/model_provenance.h's export_provenance); neither = raw.
struct MapModelSource {
  std::string export_file;
  std::shared_ptr<const LoadedCheckpoint> checkpoint;
  std::string checkpoint_path;
  ExportProvenance provenance;
};

struct MapBuildOptions {
  std::string out;                  // the map folder
  bool overwrite = false;           // replace an earlier map there
  int64_t seq_len = 0;              // L; 0 = the model's (its training L), 5 without a model
  std::vector<double> velocities = {1.0};  // map frames per query frame tried (match/velocity.h)
  double radius = 10;               // localisation radius in position units (correct match, confidence)
  std::vector<int64_t> image_size;  // patchnorm [width, height] of the images; empty = 64 x 32
  int64_t patch = 8;                // patchnorm patch side
  int utm_zone = 0;                 // descriptor maps: their positions' UTM zone (0 = none)
  bool north = true;                // and hemisphere
  Precision precision = Precision::kAuto;  // the model's forward pass while embedding (runtime/precision.h)
  MapSource calibrate;              // a second drive with ground truth; not given = no calibration
  double target_precision = 0.99;   // what calibration aims for
  LocalizerOptions localizer;       // the localiser calibration runs (track_window, lost_after, ...)

  // UserError("--radius: expected ...") for the first bad value.
  void check() const;
};

// Builds the map of `reference` through `model` into options.out (staged, then renamed),
// calibrates it on options.calibrate when given, and returns its manifest. Shows progress while
// describing and embedding. UserError for bad input, naming the file: a traversal folder's
// errors, a model for other descriptors ("model.pt: model is for 4096-D descriptors, the
// patchnorm images are 2048-D"), positions of another frame count, a map too short for L.
MapManifest build_map(const MapSource& reference, const MapModelSource& model, const MapBuildOptions& options);

}  // namespace seqmatchnet
