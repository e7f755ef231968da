// read_ros_bag_log and write_ros_bag_frames (ros_bag.h), through rosbag_storage 1.15 and the
// sensor_msgs message headers; raw images are encoded with OpenCV's imgcodecs.
#include "seqmatchnet/data/route/ros_bag.h"

#include <console_bridge/console.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/NavSatFix.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/image_message.h"
#include "seqmatchnet/data/route/utm.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

const char* kImageType = "sensor_msgs/Image";
const char* kCompressedType = "sensor_msgs/CompressedImage";
const char* kNavSatFixType = "sensor_msgs/NavSatFix";

// ROS's own console (console_bridge, which rosbag_storage and cpp_common log through) taken over
// while a bag is open: a damaged record would otherwise print "Error: Received an invalid TCPROS
// header ... at line 89 in ./cpp_common/src/header.cpp" before our one line. Its errors are kept
// to complete that line (rosbag's exception alone says only "Error parsing header"); the rest
// goes to the debug log.
class RosConsoleCapture : public console_bridge::OutputHandler {
 public:
  RosConsoleCapture() { console_bridge::useOutputHandler(this); }
  ~RosConsoleCapture() override { console_bridge::restorePreviousOutputHandler(); }
  RosConsoleCapture(const RosConsoleCapture&) = delete;
  RosConsoleCapture& operator=(const RosConsoleCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/, int /*line*/) override {
    spdlog::debug("rosbag: {}", text);
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) last_error_ = text;
  }
  // "<what> (<the console's last error>)", or `what` when it said nothing more.
  std::string with_last_error(const std::string& what) const {
    if (last_error_.empty() || what.find(last_error_) != std::string::npos) return what;
    return what + " (" + last_error_ + ")";
  }

 private:
  std::string last_error_;
};

// Opens the bag for reading, wording rosbag's exceptions with the file.
class OpenBag {
 public:
  explicit OpenBag(const std::string& path) : path_(path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw UserError(path + ": file not found");
    if (fs::is_directory(path, ec)) throw UserError(path + ": is a folder, expected a ROS 1 bag file");
    try {
      bag_.open(path, rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw UserError(path + ": cannot read as a ROS 1 bag: " + console_.with_last_error(e.what()));
    }
  }
  rosbag::Bag& bag() { return bag_; }

  // The type of `topic`, checked against the types expected; `option` names the flag for messages.
  std::string topic_type(const std::string& topic, const std::vector<std::string>& expected, const char* option) {
    std::map<std::string, std::string> types;
    rosbag::View all(bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
    const auto it = types.find(topic);
    if (it == types.end()) {
      std::string listed;
      for (const auto& [name, type] : types) listed += (listed.empty() ? "" : ", ") + name + " (" + type + ")";
      throw UserError(fmt::format("{}: no topic '{}' ({}: the bag has {})", path_, topic, option,
                                  listed.empty() ? std::string("no topics") : listed));
    }
    if (std::find(expected.begin(), expected.end(), it->second) == expected.end()) {
      std::string wanted;
      for (const std::string& e : expected) wanted += (wanted.empty() ? "" : " or ") + e;
      throw UserError(fmt::format("{}: topic '{}' holds {}, expected {} ({})", path_, topic, it->second, wanted, option));
    }
    return it->second;
  }

  // Runs `visit(message index, instance)` over the messages of `topic`, in the bag's order,
  // wording a damaged chunk with the file.
  template <typename Visit>
  void for_each(const std::string& topic, Visit visit) {
    try {
      rosbag::View view(bag_, rosbag::TopicQuery(topic));
      int64_t index = 0;
      for (const rosbag::MessageInstance& m : view) visit(index++, m);
    } catch (const rosbag::BagException& e) {
      throw UserError(path_ + ": cannot read topic '" + topic + "': " + console_.with_last_error(e.what()));
    } catch (const ros::Exception& e) {  // a message whose bytes do not deserialise
      throw UserError(path_ + ": cannot read topic '" + topic + "': " + console_.with_last_error(e.what()));
    }
  }

 private:
  std::string path_;
  RosConsoleCapture console_;  // before bag_: it outlives the bag's close, which may log too
  rosbag::Bag bag_;
};

std::string where(const RosBagLog& log, const std::string& topic, int64_t message) {
  return fmt::format("{}: {} message {}", log.bag, topic, message);
}

// The message as T; null from rosbag means its definition differs from T's (another MD5 sum).
template <typename T>
boost::shared_ptr<T> instantiated(const RosBagLog& log, const std::string& topic, int64_t message,
                                  const rosbag::MessageInstance& m) {
  boost::shared_ptr<T> msg = m.instantiate<T>();
  if (!msg) {
    throw UserError(where(log, topic, message) + ": its " + m.getDataType() + " definition (MD5 " + m.getMD5Sum() +
                    ") is not the one this build reads (" + ros::message_traits::MD5Sum<T>::value() + ")");
  }
  return msg;
}

double stamp_seconds(const RosBagLog& log, const std::string& topic, int64_t message, const ros::Time& stamp) {
  if (stamp.isZero()) {
    throw UserError(where(log, topic, message) + " has header stamp 0 (expected the time the sensor took it)");
  }
  return stamp.toSec();
}

// The extension a compressed image's bytes are written with, checked against their first bytes.
std::string compressed_extension(const RosBagLog& log, int64_t message, const sensor_msgs::CompressedImage& image) {
  std::string problem;
  const std::string extension = compressed_image_extension(image.format, image.data.data(), image.data.size(), &problem);
  if (extension.empty()) throw UserError(where(log, log.topics.image_topic, message) + ": " + problem);
  return extension;
}

// Checks a raw image's encoding and size.
void check_raw_image(const RosBagLog& log, int64_t message, const sensor_msgs::Image& image) {
  const std::string problem = raw_image_problem(raw_image_message(image));
  if (!problem.empty()) throw UserError(where(log, log.topics.image_topic, message) + ": " + problem);
}

// A raw image as PNG bytes, alpha kept: decode_image reads back decode_raw_image's pixels.
std::vector<unsigned char> raw_image_png(const RosBagLog& log, int64_t message, const sensor_msgs::Image& image) {
  const std::string at = where(log, log.topics.image_topic, message);
  const cv::Mat pixels = raw_image_pixels(raw_image_message(image), at);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", pixels, png)) throw UserError(at + ": cannot encode the image as PNG");
  return png;
}

}  // namespace

RosBagLog read_ros_bag_log(const std::string& bag, const RosBagTopics& topics, int utm_zone) {
  if (topics.image_topic.empty()) throw UserError("--image-topic: expected the bag's image topic (e.g. /camera/image_raw)");
  if (topics.gps_topic.empty()) throw UserError("--gps-topic: expected the bag's sensor_msgs/NavSatFix topic (e.g. /gps/fix)");
  RosBagLog log;
  log.bag = bag;
  log.topics = topics;
  OpenBag open(bag);
  log.image_type = open.topic_type(topics.image_topic, {kImageType, kCompressedType}, "--image-topic");
  open.topic_type(topics.gps_topic, {kNavSatFixType}, "--gps-topic");

  const bool compressed = log.image_type == kCompressedType;
  open.for_each(topics.image_topic, [&](int64_t index, const rosbag::MessageInstance& m) {
    RosBagImage image;
    image.message = index;
    if (compressed) {
      const auto msg = instantiated<sensor_msgs::CompressedImage>(log, topics.image_topic, index, m);
      image.stamp = stamp_seconds(log, topics.image_topic, index, msg->header.stamp);
      image.extension = compressed_extension(log, index, *msg);
    } else {
      const auto msg = instantiated<sensor_msgs::Image>(log, topics.image_topic, index, m);
      image.stamp = stamp_seconds(log, topics.image_topic, index, msg->header.stamp);
      check_raw_image(log, index, *msg);
      image.extension = ".png";
    }
    log.images.push_back(image);
  });
  std::stable_sort(log.images.begin(), log.images.end(),
                   [](const RosBagImage& a, const RosBagImage& b) { return a.stamp < b.stamp; });

  // Fixes, in stamp order before projecting: the projector takes its zone from the first fix.
  struct Fix {
    int64_t message;
    double t, lat, lon;
  };
  std::vector<Fix> fixes;
  int64_t messages = 0;
  open.for_each(topics.gps_topic, [&](int64_t index, const rosbag::MessageInstance& m) {
    ++messages;
    const auto msg = instantiated<sensor_msgs::NavSatFix>(log, topics.gps_topic, index, m);
    if (msg->status.status == sensor_msgs::NavSatStatus::STATUS_NO_FIX || !std::isfinite(msg->latitude) ||
        !std::isfinite(msg->longitude)) {
      ++log.fixes_without_position;
      return;
    }
    fixes.push_back({index, stamp_seconds(log, topics.gps_topic, index, msg->header.stamp), msg->latitude, msg->longitude});
  });
  if (fixes.empty()) {
    throw UserError(messages == 0 ? fmt::format("{}: {} has no messages (expected NavSatFix fixes)", bag, topics.gps_topic)
                                  : fmt::format("{}: {} has no fix with a position ({} messages, all with status "
                                                "NO_FIX or NaN)", bag, topics.gps_topic, messages));
  }
  std::stable_sort(fixes.begin(), fixes.end(), [](const Fix& a, const Fix& b) { return a.t < b.t; });
  log.track.source = fmt::format("{} ({})", bag, topics.gps_topic);
  log.track.has_times = true;
  log.track.projected = true;
  UtmProjector projector(utm_zone);
  for (const Fix& f : fixes) {
    const UtmPosition p = projector.project(f.lat, f.lon, where(log, topics.gps_topic, f.message));
    GpsFix fix;
    fix.t = f.t;
    fix.easting = p.easting;
    fix.northing = p.northing;
    log.track.fixes.push_back(fix);
  }
  log.track.zone = projector.zone();
  log.track.north = projector.north();
  return log;
}

std::vector<RouteFrame> ros_bag_candidates(const RosBagLog& log, const std::string& frames_dir) {
  const std::string bag_name = fs::path(log.bag).filename().string();
  std::vector<RouteFrame> out;
  for (const RosBagImage& image : log.images) {
    RouteFrame f;
    f.file = (fs::path(frames_dir) / fmt::format("{:06d}{}", image.message, image.extension)).string();
    f.name = fmt::format("{}#{}", bag_name, image.message);
    f.t = image.stamp;
    out.push_back(f);
  }
  return out;
}

void write_ros_bag_frames(const RosBagLog& log, const std::string& frames_dir, const std::vector<RouteFrame>& frames) {
  std::map<std::string, int64_t> message_of_file;  // candidate file -> message index
  const std::vector<RouteFrame> candidates = ros_bag_candidates(log, frames_dir);
  for (size_t i = 0; i < candidates.size(); ++i) message_of_file[candidates[i].file] = log.images[i].message;
  std::map<int64_t, std::string> wanted;  // message index -> file
  for (const RouteFrame& f : frames) {
    const auto it = message_of_file.find(f.file);
    if (it == message_of_file.end()) throw UserError(f.file + ": not a frame of " + log.bag + "'s " + log.topics.image_topic);
    wanted[it->second] = f.file;
  }
  std::error_code ec;
  fs::create_directories(frames_dir, ec);
  if (ec) throw UserError(frames_dir + ": cannot create the folder: " + ec.message());
  if (wanted.empty()) return;
  OpenBag open(log.bag);
  const bool compressed = log.image_type == kCompressedType;
  open.for_each(log.topics.image_topic, [&](int64_t index, const rosbag::MessageInstance& m) {
    const auto it = wanted.find(index);
    if (it == wanted.end()) return;
    if (compressed) {
      const auto msg = instantiated<sensor_msgs::CompressedImage>(log, log.topics.image_topic, index, m);
      write_bytes_file(it->second, msg->data.data(), msg->data.size());
      return;
    }
    const auto msg = instantiated<sensor_msgs::Image>(log, log.topics.image_topic, index, m);
    std::vector<unsigned char> png;
    try {
      png = raw_image_png(log, index, *msg);
    } catch (const cv::Exception& e) {  // checked on reading; a message that changed since is still one line
      throw UserError(where(log, log.topics.image_topic, index) + ": cannot encode the image as PNG: " + e.err);
    }
    write_bytes_file(it->second, png.data(), png.size());
  });
}

}  // namespace seqmatchnet
