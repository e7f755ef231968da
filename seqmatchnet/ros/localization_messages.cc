#include "seqmatchnet/ros/localization_messages.h"

#include <cmath>

namespace seqmatchnet {

namespace {

double or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

uint8_t state_code(LocalizerState state) {
  switch (state) {
    case LocalizerState::kLost:
      return seqmatchnet_msgs::Match::LOST;
    case LocalizerState::kLocalised:
      return seqmatchnet_msgs::Match::LOCALISED;
    case LocalizerState::kSkipped:
      return seqmatchnet_msgs::Match::SKIPPED;
  }
  return seqmatchnet_msgs::Match::SKIPPED;
}

std_msgs::Header header_of(const MessageHeader& h) {
  std_msgs::Header out;
  out.stamp = h.stamp;
  out.frame_id = h.frame_id;
  return out;
}

}  // namespace

PositionCovariance position_covariance(const LocalizedFrame& row, double radius) {
  const double floor = (radius / 2) * (radius / 2);
  PositionCovariance c;
  c.xx = or_zero(row.spread_xx) + floor;
  c.xy = or_zero(row.spread_xy);
  c.yy = or_zero(row.spread_yy) + floor;
  return c;
}

geometry_msgs::PoseWithCovarianceStamped pose_message(const LocalizedFrame& row, const MessageHeader& header,
                                                      double radius) {
  geometry_msgs::PoseWithCovarianceStamped m;
  m.header = header_of(header);
  m.pose.pose.position.x = or_zero(row.x);
  m.pose.pose.position.y = or_zero(row.y);
  m.pose.pose.position.z = 0;
  m.pose.pose.orientation.w = 1;
  const PositionCovariance c = position_covariance(row, radius);
  auto& cov = m.pose.covariance;  // 6 x 6, row-major: x, y, z, rot x, rot y, rot z
  cov.fill(0);
  cov[0 * 6 + 0] = c.xx;
  cov[0 * 6 + 1] = cov[1 * 6 + 0] = c.xy;
  cov[1 * 6 + 1] = c.yy;
  for (int i = 2; i < 6; ++i) cov[i * 6 + i] = kUnknownVariance;
  return m;
}

sensor_msgs::NavSatFix fix_message(const LocalizedFrame& row, const MessageHeader& header, double radius) {
  sensor_msgs::NavSatFix m;
  m.header = header_of(header);
  m.altitude = std::nan("");
  m.position_covariance.fill(0);
  const bool fixed = row.state == LocalizerState::kLocalised && std::isfinite(row.lat) && std::isfinite(row.lon);
  if (!fixed) {
    m.status.status = sensor_msgs::NavSatStatus::STATUS_NO_FIX;
    m.status.service = 0;
    m.latitude = m.longitude = std::nan("");
    m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
    return m;
  }
  m.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  m.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  m.latitude = row.lat;
  m.longitude = row.lon;
  // East, north, up (ENU), row-major: UTM easting is east, northing north.
  const PositionCovariance c = position_covariance(row, radius);
  m.position_covariance[0] = c.xx;
  m.position_covariance[1] = m.position_covariance[3] = c.xy;
  m.position_covariance[4] = c.yy;
  m.position_covariance[8] = kUnknownVariance;
  m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_APPROXIMATED;
  return m;
}

seqmatchnet_msgs::Match match_message(const LocalizedFrame& row, const MessageHeader& header, double threshold) {
  seqmatchnet_msgs::Match m;
  m.header = header_of(header);
  m.frame = row.frame;
  m.name = row.name;
  m.state = state_code(row.state);
  m.search = choice_name(row.search);
  m.window = row.window;
  m.reference = row.reference;
  m.reference_name = row.reference_name;
  m.x = row.x;
  m.y = row.y;
  m.lat = row.lat;
  m.lon = row.lon;
  m.distance = row.distance;
  m.confidence = row.confidence;
  m.accepted = row.accepted;
  m.threshold = threshold;
  m.latency_ms = row.latency_ms;
  m.spread_xx = row.spread_xx;
  m.spread_xy = row.spread_xy;
  m.spread_yy = row.spread_yy;
  m.near_best = row.near_best;
  m.top_references = row.top_references;
  m.top_distances = row.top_distances;
  m.error = row.error;
  return m;
}

}  // namespace seqmatchnet
