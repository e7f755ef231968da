#include "seqmatchnet/ros/ros_node_options.h"

#include <cctype>
#include <filesystem>

namespace seqmatchnet {

bool is_ros_name(const std::string& name) {
  const auto letter = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  if (name.empty() || name == "/" || name == "~" || name.back() == '/' || name.find("//") != std::string::npos) return false;
  if (!letter(name[0]) && name[0] != '/' && name[0] != '~') return false;
  for (size_t i = 1; i < name.size(); ++i) {
    if (!letter(name[i]) && !digit(name[i]) && name[i] != '_' && name[i] != '/') return false;
  }
  return true;
}

void RosNodeOptions::check(const std::string& prefix) const {
  require(!map.empty(), prefix, "map", "a map bundle folder (seqmatchnet map --out MAP)");
  require(!image_topic.empty(), prefix, "image_topic", "the camera's image topic, e.g. /camera/image_raw");
  require(is_ros_name(image_topic), prefix, "image_topic",
          "a ROS topic name (letters, digits, _ and /), got '" + image_topic + "'");
  require(!frame_id.empty() && frame_id.find_first_of(" \t\n") == std::string::npos, prefix, "frame_id",
          "a frame name without spaces (REP 105: map), got '" + frame_id + "'");
  const std::string ext = std::filesystem::path(out).extension().string();
  require(out.empty() || ext == ".csv" || ext == ".jsonl", prefix, "out",
          "a .csv or .jsonl file for the rows, got '" + out + "'");
  require(queue_size >= 1, prefix, "queue_size", "at least 1 image, got " + std::to_string(queue_size));
  require(warn_every_seconds > 0, prefix, "warn_every_seconds", "a period > 0 seconds");
  require(master_check_seconds > 0, prefix, "master_check_seconds", "a period > 0 seconds");
  require(status_every_seconds >= 0, prefix, "status_every_seconds", "a period >= 0 seconds (0 = no status lines)");
  for (const std::string& r : remappings) {
    require(r.find(":=") != std::string::npos && r.find(":=") > 0, prefix, "remappings",
            "ROS remappings from:=to (e.g. __ns:=robot1), got '" + r + "'");
  }
  localizer.check(prefix);
}

}  // namespace seqmatchnet
