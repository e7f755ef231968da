#pragma once
// The options of the ROS 1 node (ros_node.h): what `seqmatchnet ros` fills from its flags. No ROS
// header, and compiled into every build, so that the command parses and checks its flags whether
// or not this build has the node.

#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/localize/localizer.h"

namespace seqmatchnet {

struct RosNodeOptions {
  std::string map;               // the map bundle folder (`seqmatchnet map`)
  std::string image_topic;       // the camera topic, e.g. /camera/image_raw
  bool compressed = false;       // the topic carries sensor_msgs/CompressedImage (e.g. .../compressed)
  std::string frame_id = "map";  // frame_id of the published poses and fixes (REP 105)
  std::string out;               // also write localize's rows here (.csv or .jsonl, row_writer.h); "" = none
  int64_t queue_size = 30;       // images waiting to be localised before the oldest are dropped
  double warn_every_seconds = 5;   // at most one bad-image warning this often (with the count since)
  double master_check_seconds = 1; // how often the master is checked (and, when back, registered with)
  double status_every_seconds = 10;  // a status line (frames, state, latency) this often; 0 = never
  // ROS remappings for ros::init, "from:=to" (e.g. __ns:=robot1, __name:=localiser).
  std::vector<std::string> remappings;
  LocalizerOptions localizer;    // search, threshold, precision, top_k, ...

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("map", map);
    v("image_topic", image_topic);
    v("compressed", compressed);
    v("frame_id", frame_id);
    v("out", out);
    v("queue_size", queue_size);
    v("warn_every_seconds", warn_every_seconds);
    v("master_check_seconds", master_check_seconds);
    v("status_every_seconds", status_every_seconds);
    v("remappings", remappings);
    v.section("localizer", localizer);
  }
  // UserError("<prefix>.<key>: expected ...") for the first bad value: no map or topic, a topic
  // or frame_id that is not a ROS name, an `out` that is neither .csv nor .jsonl, queue_size < 1, a
  // period <= 0 (status: < 0), a remapping without ":="; then localizer.check(prefix).
  void check(const std::string& prefix) const;
};

// Whether `name` is a ROS graph resource name (wiki.ros.org/Names): a letter, '/' or '~' first,
// then letters, digits, '_' and '/', no empty segment ("//") and no trailing '/'.
bool is_ros_name(const std::string& name);

}  // namespace seqmatchnet
