#pragma once
// One localised frame (localize/localizer.h's LocalizedFrame) as the messages the node publishes,
// stamped with the image's stamp, in the map frame (REP 105 `map` by default):
//
//   /seqmatchnet/pose   geometry_msgs/PoseWithCovarianceStamped  the matched place, while localised
//   /seqmatchnet/fix    sensor_msgs/NavSatFix                     its lat / lon (maps with a UTM zone);
//                                                                 status NO_FIX while lost or skipped
//   /seqmatchnet/match  seqmatchnet_msgs/Match                    every field of the row (ros/msg/Match.msg)
//
// Only values: no node, no topics (ros_node.h publishes them).

#include <string>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/time.h>
#include <sensor_msgs/NavSatFix.h>
#include <seqmatchnet_msgs/Match.h>

#include "seqmatchnet/localize/localizer.h"

namespace seqmatchnet {

// The variance given to what the map does not know (height, and the orientation of a place): a
// filter (robot_localization, AMCL) then takes nothing from it.
inline constexpr double kUnknownVariance = 1e6;

// The covariance of the matched place's position, in squared position units (m^2 for UTM maps):
// the spread of the near-best matches along the route (LocalizedFrame::spread_*, 0 where NaN)
// plus (radius / 2)^2 on the diagonal, the map's radius being the distance within which a match
// counts as correct (so one unrivalled match is still a place within about the radius, at two
// standard deviations, never a point).
struct PositionCovariance {
  double xx = 0, xy = 0, yy = 0;
};
PositionCovariance position_covariance(const LocalizedFrame& row, double radius);

// Where each message is: the image's stamp and the frame the poses are in.
struct MessageHeader {
  ros::Time stamp;
  std::string frame_id = "map";
};

// The matched place as a pose: position (x, y, 0) (y = 0 for a map of 1-D positions), orientation
// the identity; covariance (row-major over x, y, z, rotation about x, y, z) position_covariance's
// in x and y, kUnknownVariance for z and the rotations. Only meaningful for a row with a match
// (reference >= 0): the node publishes it while the state is `localised`.
geometry_msgs::PoseWithCovarianceStamped pose_message(const LocalizedFrame& row, const MessageHeader& header,
                                                      double radius);

// The matched place as a GPS fix: STATUS_FIX (service GPS) with its lat / lon while localised,
// position_covariance in the east / north entries (COVARIANCE_TYPE_APPROXIMATED); STATUS_NO_FIX,
// NaN position and COVARIANCE_TYPE_UNKNOWN while lost or skipped. Altitude NaN (unknown, as
// sensor_msgs documents). For a map whose positions are UTM (manifest.has_latlon()).
sensor_msgs::NavSatFix fix_message(const LocalizedFrame& row, const MessageHeader& header, double radius);

// Every field of the row, `threshold` the acceptance threshold in use (Localizer::threshold()).
seqmatchnet_msgs::Match match_message(const LocalizedFrame& row, const MessageHeader& header, double threshold);

}  // namespace seqmatchnet
