// seqmatchnet map --reference TRAVERSAL_DIR [--checkpoint best.pt | --model export.pt] [--seq-len L]
//                 [--calibrate QUERY_TRAVERSAL_DIR [--target-precision 0.99]] [--radius M] --out MAP
// seqmatchnet map --descriptors R.npy --positions P.npy [--names N.txt] ... --out MAP

#include <iostream>

#include <fmt/format.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/describe_options.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/localize/map_build.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/model/checkpoint.h"

namespace seqmatchnet::cli {

namespace {

struct MapArgs {
  MapSource reference, calibrate;
  std::string checkpoint, model;
  std::string image_size, utm_zone;
  MapBuildOptions options;
  int64_t threads = 0;
};

// "33N" / "33S" / "33" (north) -> zone and hemisphere.
void parse_utm_zone(const std::string& text, MapBuildOptions& o) {
  std::string digits = text;
  o.north = true;
  if (!digits.empty() && (digits.back() == 'N' || digits.back() == 'n' || digits.back() == 'S' || digits.back() == 's')) {
    o.north = digits.back() == 'N' || digits.back() == 'n';
    digits.pop_back();
  }
  try {
    size_t used = 0;
    o.utm_zone = std::stoi(digits, &used);
    if (used != digits.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw UserError("--utm-zone: expected a zone 1-60 with its hemisphere, e.g. 33N or 19S, got '" + text + "'");
  }
}

int run_map(MapArgs a) {
  if (!a.checkpoint.empty() && !a.model.empty()) throw UserError("--checkpoint and --model: give one of them, not both");
  configure_threads(a.threads);
  if (!a.image_size.empty()) a.options.image_size = parse_image_size(a.image_size, "--image-size");
  if (!a.utm_zone.empty()) parse_utm_zone(a.utm_zone, a.options);
  a.options.calibrate = a.calibrate;
  MapModelSource model;
  model.export_file = a.model;
  if (!a.checkpoint.empty()) {
    auto loaded = std::make_shared<LoadedCheckpoint>(load_model(a.checkpoint, torch::kCPU));
    model.provenance = export_provenance(*loaded, a.checkpoint);
    model.checkpoint = loaded;
    model.checkpoint_path = a.checkpoint;
  }
  const MapManifest m = build_map(a.reference, model, a.options);
  std::cout << fmt::format("wrote the map {} ({} frames, model {}, {}-D, L = {}{})\n", a.options.out, m.frames,
                           choice_name(m.model), m.dim, m.seq_len, m.has_latlon() ? ", with lat / lon" : "");
  for (const auto& [mode, c] : {std::pair<const char*, const MapCalibration&>{"track", m.track}, {"global", m.global}}) {
    if (!c.calibrated) continue;
    std::cout << (c.threshold < 0 ? fmt::format("  --search {}: no threshold reached precision {:.3f}\n", mode, c.target_precision)
                                  : fmt::format("  --search {}: threshold {:.4f}: precision {:.3f}, recall {:.3f} on {} frames "
                                                "of {}\n",
                                                mode, c.threshold, c.precision, c.recall, c.frames, c.query));
  }
  std::cout << std::flush;
  return 0;
}

}  // namespace

void add_map_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* cmd = root.add_subcommand(
      "map", "Build a map bundle a robot localises against: the reference frames through the model, their places, the "
             "model itself and checksums, optionally calibrated on a second drive");
  cmd->add_option("--reference", a->reference.traversal, "Traversal folder of the map's drive (as `dataset` writes it)");
  cmd->add_option("--descriptors", a->reference.descriptors,
                  "Instead of --reference: descriptors made elsewhere, [N, D] (.npy or file.h5:/dataset)");
  cmd->add_option("--positions", a->reference.positions, "With --descriptors: [N, 1] or [N, 2] positions (metres)");
  cmd->add_option("--names", a->reference.names, "With --descriptors: one frame name per line (default: row numbers)");
  cmd->add_option("--bounds", a->reference.seq_bounds, "With --descriptors: [N, 2] sequence bounds (default: one sequence)");
  cmd->add_option("--timestamps", a->reference.timestamps, "With --descriptors: [N, 1] seconds");
  cmd->add_option("--utm-zone", a->utm_zone,
                  "With --descriptors: the positions' UTM zone and hemisphere, e.g. 33N (then the map has lat / lon)");
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint from train: exported into the map as model.pt");
  cmd->add_option("--model", a->model, "TorchScript export (from `seqmatchnet export`): copied into the map");
  cmd->add_option("--seq-len", a->options.seq_len, "Frames L per trailing window (default: the model's, else 5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--velocities", a->options.velocities,
                  "Map frames per query frame tried, e.g. 1,1.5,2 (default 1)")
      ->delimiter(',');
  cmd->add_option("--radius", a->options.radius,
                  "Localisation radius in position units (a correct match, the confidence's rival places; default 10)");
  cmd->add_option("--image-size", a->image_size, "Patch-normalised thumbnails of WIDTHxHEIGHT (default 64x32)");
  cmd->add_option("--patch", a->options.patch, "Patch side of the thumbnails (default 8)");
  add_choice_option(cmd, "--precision", a->options.precision,
                    "The model's forward pass while embedding: fp32, bf16 or auto (bf16 where the CPU has it)");
  cmd->add_option("--calibrate", a->calibrate.traversal,
                  "A second drive's traversal folder with ground truth: stores the confidence threshold at "
                  "--target-precision for each search mode");
  cmd->add_option("--calibrate-descriptors", a->calibrate.descriptors,
                  "Instead of --calibrate, for a map of --descriptors: the second drive's descriptors");
  cmd->add_option("--calibrate-positions", a->calibrate.positions, "With --calibrate-descriptors: their positions");
  cmd->add_option("--calibrate-bounds", a->calibrate.seq_bounds, "With --calibrate-descriptors: their sequence bounds");
  cmd->add_option("--target-precision", a->options.target_precision,
                  "Share of accepted matches that must be right on the calibration drive (default 0.99)");
  cmd->add_option("--track-window", a->options.localizer.track_window,
                  "Calibration's localiser: map frames each side of the expected place while tracking (default 50)");
  cmd->add_option("--lost-after", a->options.localizer.lost_after,
                  "Calibration's localiser: frames without an accepted match that lose the robot (default 5)");
  cmd->add_option("--out", a->options.out, "The map's folder (written whole or not at all)")->required();
  cmd->add_flag("--overwrite", a->options.overwrite, "Replace an earlier map in --out");
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->check(CLI::NonNegativeNumber);
  cmd->callback([a, selected] { *selected = [a] { return run_map(*a); }; });
}

}  // namespace seqmatchnet::cli
