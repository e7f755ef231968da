# One camera frame localised by the seqmatchnet node (`seqmatchnet ros`, topic /seqmatchnet/match):
# the row `seqmatchnet localize` writes for it. Numbers that do not apply are NaN (reals) or -1.
std_msgs/Header header      # the image's stamp; frame_id the node's map frame (--frame-id)

uint8 LOST=0                # no match accepted yet, or lost again after lost_after doubtful frames
uint8 LOCALISED=1           # a match was accepted and the robot is being tracked
uint8 SKIPPED=2             # the image could not be read (error says why)

int64 frame                 # arrival number since the node started, 0-based, skipped frames included
string name                 # the image: "<topic>@<header.stamp as seconds.nanoseconds>"
uint8 state                 # LOST, LOCALISED or SKIPPED
string search               # "track" or "global": the search that scored this frame
int64 window                # query frames in the trailing window (1..L; 0 when skipped)
int64 reference             # the best map frame (row of the map), -1 when skipped
string reference_name       # its name in the map
float64 x                   # its position: UTM easting (m) or the map's own first coordinate
float64 y                   # UTM northing (m) or the second coordinate (NaN for 1-D positions)
float64 lat                 # WGS84 degrees, NaN where the map has no UTM zone
float64 lon
float64 distance            # the best sequence distance
float64 confidence          # uniqueness ratio in [0, 1], lower = surer
bool accepted               # confidence <= the map's calibrated threshold
float64 threshold           # that threshold (negative: none, nothing is accepted)
float64 latency_ms          # from the message's arrival to this match: decoding and localising
float64 spread_xx           # where the near-best matches lie around the best one (squared position
float64 spread_xy           # units): what the pose's covariance is made from
float64 spread_yy
int64 near_best             # how many map frames that spread is over
int64[] top_references      # the --top-k best map frames, best first (empty without --top-k)
float64[] top_distances     # their sequence distances
string error                # why a skipped frame was skipped (one line), else empty
