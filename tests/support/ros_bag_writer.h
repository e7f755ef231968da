#pragma once
// ROS 1 bags written by the tests themselves, through rosbag_storage: an image topic (raw
// sensor_msgs/Image or sensor_msgs/CompressedImage) and a sensor_msgs/NavSatFix topic, each
// message stamped in its header (and recorded at that time unless a test says otherwise).

#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/NavSatFix.h>

#include <cstdint>
#include <string>
#include <vector>

namespace seqmatchnet::test {

inline ros::Time ros_time(double seconds) {
  ros::Time t;
  t.fromSec(seconds);
  return t;
}

// A raw image message: `encoding`, width x height, `bytes_per_pixel`, data as given (row-major,
// step = width * bytes_per_pixel).
inline sensor_msgs::Image raw_image(double stamp, const std::string& encoding, uint32_t width, uint32_t height,
                                    uint32_t bytes_per_pixel, std::vector<uint8_t> data) {
  sensor_msgs::Image m;
  if (stamp != 0) m.header.stamp = ros_time(stamp);
  m.encoding = encoding;
  m.width = width;
  m.height = height;
  m.step = width * bytes_per_pixel;
  m.is_bigendian = 0;
  m.data = std::move(data);
  return m;
}

inline sensor_msgs::CompressedImage compressed_image(double stamp, const std::string& format, std::vector<uint8_t> data) {
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros_time(stamp);
  m.format = format;
  m.data = std::move(data);
  return m;
}

// A fix; status -1 is NO_FIX, 0 a fix.
inline sensor_msgs::NavSatFix nav_sat_fix(double stamp, double lat, double lon, int8_t status = 0) {
  sensor_msgs::NavSatFix m;
  if (stamp != 0) m.header.stamp = ros_time(stamp);
  m.status.status = status;
  m.latitude = lat;
  m.longitude = lon;
  m.altitude = 100;
  return m;
}

// Writes a bag: every message on its topic, recorded at `record_time` when given, else at its
// header stamp (or at 1 s for a stamp of 0, which rosbag refuses as a record time). A bag is
// read back in record-time order.
class TestBag {
 public:
  explicit TestBag(const std::string& path, rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed) {
    bag_.open(path, rosbag::bagmode::Write);
    bag_.setCompression(compression);
  }
  template <typename Message>
  void write(const std::string& topic, const Message& m, double record_time = 0) {
    bag_.write(topic, record_time != 0 ? ros_time(record_time) : m.header.stamp.isZero() ? ros_time(1) : m.header.stamp, m);
  }
  void close() { bag_.close(); }

 private:
  rosbag::Bag bag_;
};

}  // namespace seqmatchnet::test
