// seqmatchnet_ros_listener OUT COUNT SECONDS: what a robot's own node sees of the seqmatchnet
// node, for the tests. Subscribes to /seqmatchnet/match, /seqmatchnet/pose and /seqmatchnet/fix
// and writes one line per message received into OUT (then renamed from OUT.tmp), once COUNT
// match messages arrived (and a second more, for the last frame's pose and fix), SECONDS passed,
// or SIGINT / SIGTERM came. It writes OUT.connected once the node's publishers are connected to it.
//
//   match <stamp> <frame_id> <frame> <state> <reference> <confidence> <accepted> <latency_ms> <window> <name> <error...>
//   pose <stamp> <frame_id> <x> <y> <covariance xx> <covariance xy> <covariance yy> <covariance zz>
//   fix <stamp> <frame_id> <status> <latitude> <longitude> <covariance type>
//
// Reals with 17 significant digits, so that they compare exactly with the node's rows.

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <sensor_msgs/NavSatFix.h>
#include <seqmatchnet_msgs/Match.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace {

std::vector<std::string> lines;
int64_t matches = 0;
volatile std::sig_atomic_t stop = 0;

std::string stamp(const std_msgs::Header& h) { return fmt::format("{}.{:09d} {}", h.stamp.sec, h.stamp.nsec, h.frame_id); }

void on_match(const seqmatchnet_msgs::Match::ConstPtr& m) {
  lines.push_back(fmt::format("match {} {} {} {} {:.17g} {} {:.17g} {} {} {}", stamp(m->header), m->frame, int(m->state),
                              m->reference, m->confidence, int(m->accepted), m->latency_ms, m->window, m->name, m->error));
  ++matches;
}
void on_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
  const auto& c = m->pose.covariance;
  lines.push_back(fmt::format("pose {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", stamp(m->header),
                              m->pose.pose.position.x, m->pose.pose.position.y, c[0], c[1], c[7], c[14]));
}
void on_fix(const sensor_msgs::NavSatFix::ConstPtr& m) {
  lines.push_back(fmt::format("fix {} {} {:.17g} {:.17g} {}", stamp(m->header), int(m->status.status), m->latitude,
                              m->longitude, int(m->position_covariance_type)));
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "seqmatchnet_test_listener", ros::init_options::NoSigintHandler);
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s OUT COUNT SECONDS\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  const int64_t count = std::stoll(argv[2]);
  const double seconds = std::stod(argv[3]);
  std::signal(SIGINT, [](int) { stop = 1; });
  std::signal(SIGTERM, [](int) { stop = 1; });
  ros::NodeHandle node;
  ros::Subscriber a = node.subscribe("/seqmatchnet/match", 10000, on_match);
  ros::Subscriber b = node.subscribe("/seqmatchnet/pose", 10000, on_pose);
  ros::Subscriber c = node.subscribe("/seqmatchnet/fix", 10000, on_fix);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  bool said_connected = false;
  while (!stop && ros::ok() && matches < count && ros::WallTime::now() < end) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    // OUT.connected once the node's three publishers are connected to us: the master knowing of
    // the subscription is not enough, a message published before the connection is lost.
    if (!said_connected && a.getNumPublishers() > 0 && b.getNumPublishers() > 0 && c.getNumPublishers() > 0) {
      std::ofstream(out + ".connected") << "connected\n";
      said_connected = true;
    }
  }
  // The last frame's pose and fix come on connections of their own, maybe just after its match.
  const ros::WallTime linger = ros::WallTime::now() + ros::WallDuration(1.0);
  while (!stop && ros::ok() && ros::WallTime::now() < linger) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
  }
  {
    std::ofstream file(out + ".tmp");
    for (const std::string& l : lines) file << l << "\n";
  }
  std::rename((out + ".tmp").c_str(), out.c_str());
  ros::shutdown();
  return 0;
}
