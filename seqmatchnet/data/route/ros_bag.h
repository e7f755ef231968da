#pragma once
// A ROS 1 bag as a camera log: the frames of one image topic (sensor_msgs/Image or
// sensor_msgs/CompressedImage) and the GPS fixes of one sensor_msgs/NavSatFix topic, both on the
// clock of their header stamps, read through rosbag_storage (Debian's librosbag-storage-dev).
//
//   RosBagLog log = read_ros_bag_log("drive.bag", {"/camera/image_raw", "/gps/fix"}, 0);
//   std::vector<RouteFrame> candidates = ros_bag_candidates(log, "out/frames");
//   BuiltRoute route = build_route(candidates, log.track, o);        // route_builder.h
//   write_ros_bag_frames(log, "out/frames", route.frames);           // the kept frames' images
//
// A bag holds its images inside it; a traversal folder lists image files. The frames kept are
// therefore written out, into a folder of the traversal (traversal_folder.h puts them in
// DIR/frames/), so that describe, train and figures read them like any folder of images.
// Everything is read and checked before the first image is written: a bad bag writes nothing.

#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/route/route_builder.h"

namespace seqmatchnet {

struct RosBagTopics {
  std::string image_topic;  // sensor_msgs/Image or sensor_msgs/CompressedImage, e.g. /camera/image_raw
  std::string gps_topic;    // sensor_msgs/NavSatFix, e.g. /gps/fix
};

// One message of the image topic.
struct RosBagImage {
  int64_t message = 0;    // its index among the topic's messages in the bag's (record-time) order, 0-based
  double stamp = 0;       // header stamp, seconds since the Unix epoch
  std::string extension;  // of the file it becomes: ".png" for a raw image (encoded on writing),
                          // ".jpg" or ".png" as a compressed image's format says (its bytes as they are)
};

struct RosBagLog {
  std::string bag;                        // the file read
  RosBagTopics topics;
  std::string image_type;                 // "sensor_msgs/Image" or "sensor_msgs/CompressedImage"
  std::vector<RosBagImage> images;        // in header-stamp order (equal stamps in record order)
  GpsTrack track;                         // the fixes with a position, UTM, in stamp order, has_times
  int64_t fixes_without_position = 0;     // NavSatFix messages with status NO_FIX or a NaN position: skipped
};

// Reads the two topics' stamps, checks every message, and projects the fixes into one UTM zone
// (utm_zone: 0 = the first fix's, 1-60 forced). A raw image must have an encoding of mono8,
// mono16, rgb8, bgr8, rgba8, bgra8, 8UC1, 8UC3, 8UC4 or 16UC1 and step * height bytes; a
// compressed one a format naming jpeg or png and bytes that start like one. UserError (one line):
//   "d.bag: file not found" / "d.bag: cannot read as a ROS 1 bag: <rosbag's reason>"
//   "d.bag: no topic '/cam' (--image-topic: the bag has /gps/fix (sensor_msgs/NavSatFix), /imu (sensor_msgs/Imu))"
//   "d.bag: topic '/imu' holds sensor_msgs/Imu, expected sensor_msgs/NavSatFix (--gps-topic)"
//   "d.bag: /cam message 4 has header stamp 0 (expected the time the sensor took it)"
//   "d.bag: /cam message 0: encoding 'bayer_rggb8' is not supported (expected one of mono8, ...)"
//   "d.bag: /cam message 2: 100 bytes of data, expected step 30 x height 4 = 120"
//   "d.bag: /cam message 2: step 7 is not a multiple of the 2 bytes of a mono16 sample"
//   "d.bag: /cam message 0: format 'tiff' names neither jpeg nor png"
//   "d.bag: /gps/fix message 3: latitude 95 is outside [-90, 90] degrees"
//   "d.bag: /gps/fix has no fix with a position (12 messages, all with status NO_FIX or NaN)"
RosBagLog read_ros_bag_log(const std::string& bag, const RosBagTopics& topics, int utm_zone);

// The route candidates, one per image in stamp order: file <frames_dir>/<message, 6 digits>
// <extension>, name "<bag's file name>#<message>", t the stamp.
std::vector<RouteFrame> ros_bag_candidates(const RosBagLog& log, const std::string& frames_dir);

// Writes the images of `frames` (candidates of ros_bag_candidates(log, frames_dir), e.g. the frames
// a route kept) to their files, each atomically, creating frames_dir: a compressed image's bytes
// as they are, a raw one as a lossless PNG (RGB and BGR as colour, 16-bit as 16-bit). UserError
// for a frame that is not one of the candidates, and for files that cannot be written.
void write_ros_bag_frames(const RosBagLog& log, const std::string& frames_dir, const std::vector<RouteFrame>& frames);

}  // namespace seqmatchnet
