#pragma once
// A traversal folder: one drive along a route, as frames with positions, written once by the
// route builder (route_builder.h) and read by everything after it (data/release/db_writer.h).
//
//   DIR/images.txt       one image path per frame; relative to DIR when the image lies under
//                        DIR's parent folder (so that DIR and its images move together), else
//                        absolute
//   DIR/positions.npy    [N, 2] float64: easting, northing in metres
//   DIR/timestamps.npy   [N, 1] float64: seconds; only when every frame's time is known
//   DIR/seq_bounds.npy   [N, 2] int64: per frame, its sequence's [start, end)
//   DIR/frames/          the frames' images, when the log held them inside it (a ROS bag,
//                        ros_bag.h) or as a video (video_log.h); images.txt then lists
//                        frames/000012.png and the like, and traversal.yaml has
//                        frames_folder: written
//   DIR/traversal.yaml   what the rest means: name, projection (UTM | none), zone, hemisphere
//                        (north | south | none), frames, sequences, how frames were matched, the
//                        track and its source files with their SHA-256, the route options and
//                        how many frames each step dropped
//
// traversal.yaml is written last: a folder without it is incomplete (a write that was cut
// short), and read_traversal_folder refuses it.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/route/route_builder.h"

namespace seqmatchnet {

// Writes `route` into `dir` as above; `name` names the traversal, `track` is where its positions
// came from and `source_files` the files it was read from (hashed into traversal.yaml). `dir` may
// be new (created with its parents) or hold an earlier traversal folder, whose files are
// replaced (a timestamps.npy the new route has no times for is removed). Every file is written
// atomically (common/atomic_file.h). `write_frames`, when given, writes the frames' images into
// traversal_frames_folder(dir) (the route's frames name files there): it runs after the folder
// was checked and its old traversal.yaml and frames/ removed, before the other files, so that a
// write cut short leaves a folder that reads as incomplete; traversal.yaml then says
// `frames_folder: written`. An existing frames/ is replaced only when it is an earlier bag's or
// video's (that key, and only numbered .png / .jpg files), and refused otherwise ("out/frames/:
// is not an earlier bag's or video's frames ..."): a folder of the user's own images there is
// never removed.
// UserError:
//   "out/: holds 'notes.txt', which is not part of a traversal folder (expected a new folder or
//    one that holds only images.txt, positions.npy, timestamps.npy, seq_bounds.npy, traversal.yaml, frames/)"
//   "out: is a file, expected a folder for the traversal"
//   "out/: the route has no frames"
// and the errors of writing and of hashing the sources ("drive.csv: file not found").
void write_traversal_folder(const std::string& dir, const std::string& name, const BuiltRoute& route,
                            const GpsTrack& track, const std::vector<std::string>& source_files, const RouteOptions& o,
                            const std::function<void()>& write_frames = {});

// DIR/frames: where write_traversal_folder's write_frames puts a log's images.
std::string traversal_frames_folder(const std::string& dir);

// A traversal folder that read_traversal_folder has checked.
struct TraversalFolder {
  std::string dir;         // as given
  std::string name;        // traversal.yaml's name
  std::string images;      // path of images.txt
  std::string positions;   // path of positions.npy
  std::string seq_bounds;  // path of seq_bounds.npy
  std::string timestamps;  // path of timestamps.npy; "" when the folder has none
  int zone = 0;            // UTM zone 1-60; 0 when not projected
  bool north = true;       // hemisphere (meaningless when not projected)
  bool projected = false;  // positions are UTM (false: a track's own x, y metres)
  int64_t frames = 0;
};

// Reads and checks `dir`: traversal.yaml's keys, and that every file is there with one row per
// frame (seq_bounds.npy's bounds valid: start <= frame < end <= frames). UserError, e.g.:
//   "t/: folder not found" / "t/: no traversal.yaml (expected a traversal folder written by the route builder)"
//   "t/traversal.yaml: frames is 'x', expected a count of frames >= 1"
//   "t/traversal.yaml: projection UTM needs a zone 1-60 and hemisphere north or south, found zone 0, hemisphere none"
//   "t/images.txt has 5 lines, expected frames = 6 (traversal.yaml)"
//   "t/positions.npy is [6, 3], expected [frames, 2] = [6, 2]"
//   "t/seq_bounds.npy: frame 3 has bounds [4, 6), expected a [start, end) around it within [0, 6]"
TraversalFolder read_traversal_folder(const std::string& dir);

// images.txt's lines, one per frame, as written (relative to the folder or absolute).
std::vector<std::string> read_traversal_images(const TraversalFolder& t);
// positions.npy: [frames, 2] easting, northing.
Matrix<double> read_traversal_positions(const TraversalFolder& t);
// seq_bounds.npy as [start, end) per frame.
std::vector<std::pair<int64_t, int64_t>> read_traversal_seq_bounds(const TraversalFolder& t);

}  // namespace seqmatchnet
