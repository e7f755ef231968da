#pragma once
// A video as a camera log: its frames as route candidates on the track's clock, and the frames a
// route kept written out as image files into the traversal folder, as a ROS bag's are
// (ros_bag.h):
//
//   std::vector<RouteFrame> candidates = video_candidates("drive.avi", "out/frames", start);
//   BuiltRoute route = build_route(candidates, track, o);   // route_builder.h
//   write_video_frames("drive.avi", route.frames);          // out/frames/000120.png, ...
//
// Files rather than the video itself, because everything that reads a traversal folder
// (data.*.traversal, describe, figures, the release .db) reads the image files images.txt lists,
// in any order, where a video gives its frames only forward from the start. Each kept frame is
// the decoded image as a lossless PNG, so it describes exactly as the video's own frame does;
// the price is disk space (about 1-2 MB a 1280x720 frame), which --every-metres divides by the
// spacing.

#include <string>
#include <vector>

#include "seqmatchnet/data/route/route_builder.h"

namespace seqmatchnet {

// One candidate per frame of `video` (decoded once, in order): name "<video>#<number>",
// video_frame its number, file <frames_dir>/<number, 6 digits>.png (written later, if kept), t
// = start_seconds + its timestamp in the video. UserError as VideoFrames (image_source.h) when
// the video cannot be opened, and "<video>: no frames decoded" when it holds none.
std::vector<RouteFrame> video_candidates(const std::string& video, const std::string& frames_dir, double start_seconds);

// Decodes `video` again and writes the image of each of `frames` (candidates of
// video_candidates, e.g. the frames a route kept) to its file as a PNG, atomically, creating
// the folder; shows progress. UserError for a frame that is not one of the video's (no
// video_frame, or beyond its end) and for files that cannot be written.
void write_video_frames(const std::string& video, const std::vector<RouteFrame>& frames);

}  // namespace seqmatchnet
