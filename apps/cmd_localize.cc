// seqmatchnet localize --map MAP (--images DIR|LIST|VIDEO [--follow] | --descriptors Q.npy)
//                      [--search track|global] [--precision fp32|bf16|auto] [--top-k K] --out OUT.csv|.jsonl

#include <iostream>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/localizer_flags.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/localize/frame_names.h"
#include "seqmatchnet/localize/localize_run.h"
#include "seqmatchnet/runtime/device.h"

namespace seqmatchnet::cli {

namespace {

struct LocalizeArgs {
  std::string map, images, descriptors, bounds, names, out;
  bool follow = false;
  double poll_seconds = 0.05;
  LocalizerOptions options;
  int64_t threads = 0;
};

int run_localize(const LocalizeArgs& a) {
  if (a.images.empty() == a.descriptors.empty()) throw UserError("--images or --descriptors: give one of them");
  if (a.follow && a.images.empty()) throw UserError("--follow: watches a folder of --images");
  configure_threads(a.threads);
  install_stop_handlers();
  Localizer localizer(a.map, a.options);
  LocalizeSummary summary;
  if (!a.images.empty()) {
    check_query_images(localizer.manifest(), a.images);
    FrameFeed feed(a.images, a.follow, a.poll_seconds);
    RowWriter writer(a.out, a.options.top_k);
    if (a.follow) spdlog::info("following {}: Ctrl-C or SIGTERM ends the run", a.images);
    summary = localize_feed(localizer, feed, writer);
  } else {
    // With --bounds, the descriptors and their bounds are read (and checked against each other) together.
    torch::Tensor rows, bounds;
    if (a.bounds.empty()) {
      rows = read_descriptor_tensor(a.descriptors);
    } else {
      Traversal query = load_traversal_files("query", {a.descriptors, "", a.bounds});
      rows = query.descriptors;
      bounds = query.seq_bounds;
    }
    check_query_rows(localizer.manifest(), rows, a.descriptors);
    RowWriter writer(a.out, a.options.top_k);
    summary = localize_rows(localizer, rows, bounds, torch::Tensor(), read_frame_names(a.names, rows.size(0), a.descriptors), writer);
  }
  std::cout << a.out << ": " << summary.line() << "\n" << std::flush;
  return summary.stopped && !a.follow ? kInterruptedExitCode : 0;
}

}  // namespace

void add_localize_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<LocalizeArgs>();
  CLI::App* cmd = root.add_subcommand(
      "localize", "Localise frames one at a time against a map bundle (the robot's mode): one row per frame with the "
                  "matched place, its confidence and whether it is accepted");
  cmd->add_option("--map", a->map, "Map bundle folder (from `seqmatchnet map`)")->required();
  cmd->add_option("--images", a->images, "Query frames: a folder, a .txt list or a video, in arrival order");
  cmd->add_flag("--follow", a->follow, "Keep watching the --images folder for new files until Ctrl-C or SIGTERM");
  cmd->add_option("--poll", a->poll_seconds, "--follow: seconds between two looks at the folder (default 0.05)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--descriptors", a->descriptors, "Instead of --images: query descriptors [M, D] (the map's input)");
  cmd->add_option("--bounds", a->bounds, "With --descriptors: [M, 2] sequence bounds (a bound restarts the window)");
  cmd->add_option("--names", a->names, "With --descriptors: one frame name per line (default: row numbers)");
  add_localizer_flags(cmd, a->options);
  cmd->add_option("--out", a->out, "Rows as they arrive: .csv or .jsonl")->required();
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->check(CLI::NonNegativeNumber);
  cmd->callback([a, selected] { *selected = [a] { return run_localize(*a); }; });
}

}  // namespace seqmatchnet::cli
