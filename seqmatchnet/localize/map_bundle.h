#pragma once
// A map bundle: the folder a robot loads, and nothing else.
//
//   MAP/manifest.json    what the map is (map_manifest.h) and the SHA-256 of every other file
//   MAP/descriptors.npy  [N, D'] float32: the reference frames through the map's model, L2-normalised rows
//   MAP/positions.npy    [N, P] float64, P 1 or 2: each frame's place (UTM easting, northing in
//                        metres for a traversal folder; the positions given otherwise)
//   MAP/latlon.npy       [N, 2] float64: WGS84 latitude, longitude in degrees; only with a UTM zone
//   MAP/names.txt        one name per frame: its image as the traversal lists it, or as given
//   MAP/timestamps.npy   [N, 1] float64 seconds; only when every frame's time is known
//   MAP/seq_bounds.npy   [N, 2] int64: [start, end) of the map sequence holding each frame
//   MAP/model.pt         the TorchScript export that embedded the frames (model/export.h,
//                        model/export_image.h); absent for raw descriptors
//   MAP/report.html      the map on one page: what it holds, where it came from, and the
//                        calibration's precision-recall curve
//
// Written whole or not at all (MapStaging): every file goes into a temporary sibling folder, which
// is renamed onto MAP at the end, so a kill or a full disk leaves the previous map (or none), never
// half of one. load_map verifies every file against the manifest's SHA-256 before using any.

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/localize/map_manifest.h"

namespace seqmatchnet {

// The tensors of a map, in memory.
struct MapContents {
  MapManifest manifest;
  torch::Tensor descriptors;  // [N, D'] float32, L2-normalised rows
  torch::Tensor positions;    // [N, P] float64, P = manifest.position_dims
  torch::Tensor latlon;       // [N, 2] float64; undefined when manifest.utm_zone is 0
  torch::Tensor seq_bounds;   // [N, 2] int64
  torch::Tensor timestamps;   // [N] float64; undefined when not manifest.has_timestamps
  std::vector<std::string> names;  // [N]
};

// A map loaded (or being built): its contents and where its model file lies.
struct LoadedMap : MapContents {
  std::string dir;         // the folder (a staging folder while the map is built)
  std::string model_path;  // dir/model.pt; "" without a model
};

// Reads and verifies the map at `dir`: manifest.json first, every file it lists against its
// SHA-256, then each file's shape against the manifest. One-line UserError naming the file:
//   "maps/a/: no manifest.json (expected a map bundle written by `seqmatchnet map`)"
//   "maps/a/descriptors.npy: damaged: its SHA-256 is not the manifest's"
//   "maps/a/positions.npy is [900, 2], expected [frames, position_dims] = [1800, 2] (manifest.json)"
LoadedMap load_map(const std::string& dir);

// A map being written: a temporary folder beside `dir` that becomes `dir` on commit(), and is
// removed if the build fails first.
//
//   MapStaging staging("maps/summer", /*overwrite=*/false);
//   export_torchscript(model, L, staging.path("model.pt"));   // files that must exist early
//   ... staging.commit(contents);                              // writes the rest, then renames
class MapStaging {
 public:
  // Refuses, before anything is built: "maps/a/: holds a map already (give --overwrite to replace
  // it)", "maps/a/: exists and is not a map bundle (expected a new folder or an earlier map)",
  // "maps/a: is a file, expected a folder for the map".
  MapStaging(const std::string& dir, bool overwrite);
  ~MapStaging();
  MapStaging(const MapStaging&) = delete;
  MapStaging& operator=(const MapStaging&) = delete;

  // The staging folder's file `name`.
  std::string path(const std::string& name) const;
  // `contents` as the map LoadedMap would read (dir = the staging folder, model_path set when
  // model.pt was put there): what calibration localises with before the commit.
  LoadedMap staged(MapContents contents) const;
  // Writes the files of `contents` (the model's, if any, is already there), report.html and
  // manifest.json with every file's SHA-256, then renames the folder onto `dir` (an earlier map
  // there is replaced: moved aside first, removed after). Returns the manifest written.
  MapManifest commit(MapContents contents);

 private:
  std::string dir_, staging_;
  bool committed_ = false;
};

}  // namespace seqmatchnet
