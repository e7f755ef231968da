// seqmatchnet ros --map MAP --image-topic T [--compressed] [--frame-id map] [--queue N] [--out ROWS.csv]
//                 [localize's localiser flags: --search, --precision, --threshold, --top-k, ...]
//                 [from:=to ...]
//
// The ROS 1 node `seqmatchnet` (seqmatchnet/ros/ros_node.h). Built where Debian's roscpp was found
// when the build was configured; elsewhere the command says so in one line (exit 2).

#include <string>

#include "apps/commands.h"
#include "apps/localizer_flags.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/ros/ros_node_options.h"
#ifdef SEQMATCHNET_ROS_NODE_ROSCPP
#include "seqmatchnet/ros/ros_node.h"
#endif

namespace seqmatchnet::cli {

namespace {

// Why this build has no node: left out by hand, or not found.
#if defined(SEQMATCHNET_ROS_NODE_OFF)
constexpr const char* kNoNode = "the build was configured with -DSEQMATCHNET_ROS_NODE=OFF";
constexpr const char* kNoNodeRemedy = "configure with -DSEQMATCHNET_ROS_NODE=ON and build again";
#else
constexpr const char* kNoNode = "roscpp was not found when the build was configured";
constexpr const char* kNoNodeRemedy =
    "scripts/install-deps.sh installs libroscpp-dev, libgeometry-msgs-dev, python3-gencpp and ros-std-msgs; then "
    "build again";
#endif

}  // namespace

std::string ros_node_support() {
#ifdef SEQMATCHNET_ROS_NODE_ROSCPP
  return std::string("ROS node: built (roscpp ") + SEQMATCHNET_ROS_NODE_ROSCPP + ")";
#else
  return std::string("ROS node: not built (") + kNoNode + ")";
#endif
}

namespace {

int run_ros(RosNodeOptions& o, const std::vector<std::string>& extras) {
  o.remappings = extras;
#ifdef SEQMATCHNET_ROS_NODE_ROSCPP
  return run_ros_node(o);
#else
  throw UserError(std::string("ros: this build has no ROS node: ") + kNoNode + " (" + kNoNodeRemedy + ")");
#endif
}

}  // namespace

void add_ros_command(CLI::App& root, Action* selected) {
  auto o = std::make_shared<RosNodeOptions>();
  CLI::App* cmd = root.add_subcommand(
      "ros", "Run the ROS 1 node `seqmatchnet`: localise a camera topic against a map bundle and publish "
             "/seqmatchnet/pose, /seqmatchnet/fix and /seqmatchnet/match (docs/robot.md)");
  cmd->add_option("--map", o->map, "The map bundle folder (seqmatchnet map --out MAP)")->required();
  cmd->add_option("--image-topic", o->image_topic, "The camera's sensor_msgs/Image topic (or CompressedImage with --compressed)")
      ->required();
  cmd->add_flag("--compressed", o->compressed, "The topic carries sensor_msgs/CompressedImage (jpeg or png)");
  cmd->add_option("--frame-id", o->frame_id, "frame_id of the published poses and fixes (default map, REP 105)");
  add_localizer_flags(cmd, o->localizer);
  cmd->add_option("--queue", o->queue_size,
                  "Images waiting to be localised before the oldest are dropped (default 30: a second of a 30 Hz camera)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "Also write every frame's row as `seqmatchnet localize --out` does (.csv or .jsonl)");
  cmd->allow_extras();  // ROS remappings: from:=to, __ns:=robot1, __name:=localiser
  cmd->footer("Arguments of the form from:=to are ROS remappings (ros::init), e.g. __ns:=robot1.");
  cmd->callback([o, cmd, selected] {
    const std::vector<std::string> extras = cmd->remaining();
    *selected = [o, extras] { return run_ros(*o, extras); };
  });
}

}  // namespace seqmatchnet::cli
