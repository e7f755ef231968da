// run_ros_node (ros_node.h), on roscpp 1.15: one thread handles the images, in arrival order, and
// watches the master between them; a second one turns a stop request into a ROS shutdown, so that
// roscpp's own waits for the master end with it.
#include "seqmatchnet/ros/ros_node.h"

#include <ros/callback_queue.h>
#include <ros/master.h>
#include <ros/names.h>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/images/image_message.h"
#include "seqmatchnet/localize/row_writer.h"
#include "seqmatchnet/ros/localization_messages.h"

namespace seqmatchnet {

namespace {

using Clock = std::chrono::steady_clock;

// At most one warning per period, saying how many were held back since the last one.
class WarningThrottle {
 public:
  explicit WarningThrottle(double period) : period_(period) {}
  void warn(const std::string& what) {
    if (last_ && seconds_since(*last_) < period_) {
      ++held_;
      return;
    }
    if (held_ > 0) {
      ROS_WARN("%s (and %lld more bad images since the last warning)", what.c_str(), static_cast<long long>(held_));
    } else {
      ROS_WARN("%s", what.c_str());
    }
    held_ = 0;
    last_ = Clock::now();
  }

 private:
  double period_;
  int64_t held_ = 0;
  std::optional<Clock::time_point> last_;
};

class Node {
 public:
  Node(const RosNodeOptions& options, Localizer localizer)
      : options_(options), localizer_(std::move(localizer)), bad_images_(options.warn_every_seconds) {
    if (!options.out.empty()) rows_ = std::make_unique<RowWriter>(options.out, options.localizer.top_k);
  }

  // Advertises the outputs and subscribes to the images: at start, and again with a master that
  // came back (it knows nothing of what the lost one had).
  void connect() {
    match_ = private_node_.advertise<seqmatchnet_msgs::Match>("match", 100);
    pose_ = private_node_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 100);
    if (localizer_.manifest().has_latlon()) fix_ = private_node_.advertise<sensor_msgs::NavSatFix>("fix", 100);
    const uint32_t queue = static_cast<uint32_t>(options_.queue_size);
    images_ = options_.compressed
                  ? node_.subscribe(options_.image_topic, queue, &Node::on_compressed, this, ros::TransportHints().tcpNoDelay())
                  : node_.subscribe(options_.image_topic, queue, &Node::on_image, this, ros::TransportHints().tcpNoDelay());
    warn_if_other_type();
  }

  void disconnect() {
    images_.shutdown();
    match_.shutdown();
    pose_.shutdown();
    fix_.shutdown();
  }

  // A status line: frames so far, the state, the last match and the latency.
  void log_status() const {
    if (frames_ == 0) {
      ROS_INFO("waiting for images on %s", ros::names::resolve(options_.image_topic).c_str());
      return;
    }
    ROS_INFO("%lld frames (%lld skipped), %s; last: map frame %lld, confidence %.3f%s; latency %.1f ms (mean)",
             static_cast<long long>(frames_), static_cast<long long>(skipped_), choice_name(last_.state).c_str(),
             static_cast<long long>(last_.reference), last_.confidence, last_.accepted ? ", accepted" : "",
             latency_sum_ms_ / static_cast<double>(frames_));
  }

  int64_t frames() const { return frames_; }

 private:
  // The subscription is typed: a topic of the other image type never delivers. Said once, at
  // each connection, when the master knows the topic.
  void warn_if_other_type() const {
    ros::master::V_TopicInfo topics;
    if (!ros::master::getTopics(topics)) return;
    const std::string resolved = ros::names::resolve(options_.image_topic);
    const std::string wanted = options_.compressed ? "sensor_msgs/CompressedImage" : "sensor_msgs/Image";
    for (const ros::master::TopicInfo& t : topics) {
      if (t.name == resolved && t.datatype != wanted) {
        ROS_WARN("%s carries %s, not %s: %s", resolved.c_str(), t.datatype.c_str(), wanted.c_str(),
                 options_.compressed ? "run without --compressed" : "add --compressed for a compressed image topic");
      }
    }
  }

  void on_image(const sensor_msgs::Image::ConstPtr& m) {
    handle(m->header, [&](const std::string& what) { return decode_raw_image(raw_image_message(*m), what); });
  }
  void on_compressed(const sensor_msgs::CompressedImage::ConstPtr& m) {
    handle(m->header, [&](const std::string& what) { return decode_compressed_image(m->format, m->data, what); });
  }

  template <class Decode>
  void handle(const std_msgs::Header& header, Decode decode) {
    const Clock::time_point arrival = Clock::now();
    // The stamp names the image: drivers and rosbag play leave header.seq as recorded, often 0.
    const std::string name = fmt::format("{}@{}.{:09d}", options_.image_topic, header.stamp.sec, header.stamp.nsec);
    const double time = header.stamp.isZero() ? LocalizedFrame::kNan : header.stamp.toSec();
    LocalizedFrame row;
    try {
      const cv::Mat image = decode(name);
      row = localizer_.localize_image(image, name, time);
    } catch (const UserError& e) {
      row = localizer_.skip(name, time, e.what());
      bad_images_.warn(std::string("skipped ") + e.what());
    }
    row.latency_ms = seconds_since(arrival) * 1e3;
    publish(row, header.stamp);
  }

  void publish(const LocalizedFrame& row, const ros::Time& stamp) {
    const MessageHeader header{stamp, options_.frame_id};
    const double radius = localizer_.manifest().radius;
    match_.publish(match_message(row, header, localizer_.threshold()));
    if (row.state == LocalizerState::kLocalised) pose_.publish(pose_message(row, header, radius));
    if (fix_) fix_.publish(fix_message(row, header, radius));
    if (rows_) rows_->write(row);
    ++frames_;
    if (row.state == LocalizerState::kSkipped) ++skipped_;
    latency_sum_ms_ += row.latency_ms;
    last_ = row;
  }

  const RosNodeOptions& options_;
  // Held for the node's life: roscpp shuts itself down when its last NodeHandle goes, which
  // disconnect() would otherwise cause (taking the console's log lines with it).
  ros::NodeHandle node_, private_node_{"~"};
  Localizer localizer_;
  WarningThrottle bad_images_;
  std::unique_ptr<RowWriter> rows_;  // options.out
  ros::Subscriber images_;
  ros::Publisher match_, pose_, fix_;
  int64_t frames_ = 0, skipped_ = 0;
  double latency_sum_ms_ = 0;
  LocalizedFrame last_;
};

// Turns a stop request (SIGINT, SIGTERM) into a ROS shutdown, which also ends roscpp's own
// waits (a registration retrying against an absent master), but only when the main thread has
// not seen the request itself within kGrace: roscpp's shutdown shuts rosconsole down too, and the
// node's last line ("stopped after N frames") was lost whenever it came first.
class StopWatcher {
 public:
  StopWatcher()
      : thread_([this] {
          while (!done_) {
            if (stop_requested()) {
              const auto deadline = std::chrono::steady_clock::now() + kGrace;
              while (!done_ && std::chrono::steady_clock::now() < deadline) {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
              }
              if (!done_) ros::requestShutdown();
              return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
        }) {}
  ~StopWatcher() {
    done_ = true;
    thread_.join();
  }
  // The main loop has ended: no shutdown is requested from here on.
  void main_loop_ended() { done_ = true; }

 private:
  // The main loop looks at stop_requested() every 50 ms when nothing blocks it.
  static constexpr std::chrono::seconds kGrace{2};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// Waits until the master answers; false when a stop came first.
bool wait_for_master() {
  bool said = false;
  while (ros::ok() && !stop_requested()) {
    if (ros::master::check()) return true;
    if (!said) ROS_INFO("waiting for the ROS master at %s", ros::master::getURI().c_str());
    said = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

}  // namespace

int run_ros_node(const RosNodeOptions& options) {
  options.check("ros");
  Localizer localizer(options.map, options.localizer);
  if (localizer.manifest().input.kind == MapInputKind::kDescriptors) {
    throw UserError(options.map + ": a map of descriptors made elsewhere (map --descriptors) cannot localise camera "
                                  "images; build it from the reference images (map --reference DIR)");
  }
  install_stop_handlers();
  // Remappings as ros::init takes them; ROS's own SIGINT handler stays out (stop_request.h's is used).
  std::vector<std::string> arguments = {"seqmatchnet"};
  arguments.insert(arguments.end(), options.remappings.begin(), options.remappings.end());
  std::vector<char*> argv;
  for (std::string& a : arguments) argv.push_back(a.data());
  int argc = static_cast<int>(argv.size());
  ros::init(argc, argv.data(), "seqmatchnet", ros::init_options::NoSigintHandler);
  // roscpp retries a registration while the master is away; bounded, so that a master lost in the
  // middle of one is noticed by the loop below rather than waited on for ever.
  ros::master::setRetryTimeout(ros::WallDuration(2.0));
  StopWatcher watcher;
  if (wait_for_master()) {
    Node node(options, std::move(localizer));
    node.connect();
    ROS_INFO("localising %s against %s", ros::names::resolve(options.image_topic).c_str(), options.map.c_str());
    bool master_up = true;
    Clock::time_point last_check = Clock::now(), last_status = Clock::now();
    ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
    while (ros::ok() && !stop_requested()) {
      queue->callAvailable(ros::WallDuration(0.05));
      if (seconds_since(last_check) >= options.master_check_seconds) {
        last_check = Clock::now();
        const bool up = ros::master::check();
        if (master_up && !up) {
          ROS_WARN("lost the ROS master at %s: going on with the connected publishers, and registering again when it "
                   "is back", ros::master::getURI().c_str());
        } else if (!master_up && up) {
          node.disconnect();
          node.connect();
          ROS_INFO("the ROS master at %s is back: topics registered again", ros::master::getURI().c_str());
        }
        master_up = up;
      }
      if (options.status_every_seconds > 0 && seconds_since(last_status) >= options.status_every_seconds) {
        last_status = Clock::now();
        node.log_status();
      }
    }
    watcher.main_loop_ended();
    ROS_INFO("stopped after %lld frames", static_cast<long long>(node.frames()));
    node.disconnect();
  }
  ros::shutdown();
  return 0;
}

}  // namespace seqmatchnet
