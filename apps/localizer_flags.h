#pragma once
// The localiser's flags (localize/localizer.h's LocalizerOptions), shared by the commands that
// localise frames as they arrive: `localize` and the ROS node `ros`.

#include <CLI/CLI.hpp>

#include "apps/choice_option.h"
#include "seqmatchnet/localize/localizer.h"

namespace seqmatchnet::cli {

inline void add_localizer_flags(CLI::App* cmd, LocalizerOptions& o) {
  add_choice_option(cmd, "--search", o.search,
                    "track (default: while localised, only the map near the expected place) or global (the whole map "
                    "every frame, as `match --online`)");
  add_choice_option(cmd, "--precision", o.precision,
                    "The model's forward pass: fp32, bf16 or auto (bf16 where the CPU has it); distances are float32");
  cmd->add_option("--threshold", o.threshold,
                  "Accept matches of confidence <= this (default: the map's calibrated threshold)");
  cmd->add_option("--top-k", o.top_k, "Also report the K best map frames of every frame")->check(CLI::NonNegativeNumber);
  cmd->add_option("--track-window", o.track_window,
                  "Map frames each side of the expected place scored while tracking (default 50)");
  cmd->add_option("--lost-after", o.lost_after,
                  "Consecutive frames without an accepted match after which the robot is lost (default 5)");
  cmd->add_option("--max-gap", o.max_gap_seconds,
                  "Seconds between two frames' times that restart the window (default 0: never)");
}

}  // namespace seqmatchnet::cli
