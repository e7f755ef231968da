#pragma once
// The subcommands of the `seqmatchnet` command line. Each add_* registers its CLI11 subcommand
// and, when parsing selects it, stores the action to run in *selected.

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace seqmatchnet::cli {

using Action = std::function<int()>;

void add_train_command(CLI::App& root, Action* selected);
void add_eval_command(CLI::App& root, Action* selected);
void add_match_command(CLI::App& root, Action* selected);
void add_export_command(CLI::App& root, Action* selected);
void add_synth_command(CLI::App& root, Action* selected);
void add_bench_command(CLI::App& root, Action* selected);
void add_reproduce_command(CLI::App& root, Action* selected);
void add_figures_command(CLI::App& root, Action* selected);
void add_info_command(CLI::App& root, Action* selected);
void add_dataset_command(CLI::App& root, Action* selected);
void add_report_command(CLI::App& root, Action* selected);
void add_describe_command(CLI::App& root, Action* selected);
void add_map_command(CLI::App& root, Action* selected);
void add_localize_command(CLI::App& root, Action* selected);
void add_ros_command(CLI::App& root, Action* selected);

// "ROS node: built (roscpp 1.15.15)" or "ROS node: not built (...)": a line of --version.
std::string ros_node_support();

}  // namespace seqmatchnet::cli
