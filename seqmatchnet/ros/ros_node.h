#pragma once
// The ROS 1 node `seqmatchnet` (`seqmatchnet ros`): camera images from a topic, each localised at
// once against a map bundle (localize/localizer.h), published as the robot's place and how sure
// it is (ros/localization_messages.h has the messages):
//
//   RosNodeOptions o;
//   o.map = "maps/summer";
//   o.image_topic = "/camera/image_raw";
//   o.check("ros");
//   return run_ros_node(o);        // until SIGINT / SIGTERM, or a ROS shutdown (rosnode kill)
//
// Subscribes to `image_topic` (sensor_msgs/Image: mono8, mono16, rgb8, bgr8, ...; or, with
// `compressed`, sensor_msgs/CompressedImage in jpeg or png) and publishes, in the node's
// namespace (/seqmatchnet/... by default), every frame's match, the pose while localised and the
// fix for a map with lat / lon. An image that cannot be read (another encoding, a wrong size or
// step, truncated data) is a skipped frame and a warning at most every `warn_every_seconds`,
// never a stop. The master is checked every `master_check_seconds`: lost, the node goes on with
// the publishers it is connected to; back (a restarted roscore on the same URI), its topics are
// registered with it again. No ROS header here: apps/ includes this one.

#include "seqmatchnet/ros/ros_node_options.h"

namespace seqmatchnet {

// Runs the node until a stop is requested (SIGINT, SIGTERM: common/stop_request.h) or ROS shuts
// it down, and returns 0; `out` gets each frame's row as it is published (localize/row_writer.h:
// whole rows only, even when stopped). Loads the map first (UserError naming its
// file for a damaged map, or one of descriptors made elsewhere, which cannot embed images); waits
// for the master (ROS_MASTER_URI) while none answers.
int run_ros_node(const RosNodeOptions& options);

}  // namespace seqmatchnet
