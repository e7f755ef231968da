// seqmatchnet dataset images --images DIR|LIST|VIDEO [--positions FILE.csv|FILE.gpx] --out DIR
//                            [--every-metres M] [--gap-seconds S] [--jump-metres J] [--name NAME]
//                            [--utm-zone Z] [--start-time T]
// seqmatchnet dataset bag --bag FILE.bag --image-topic T --gps-topic G --out DIR [the route options above]
// seqmatchnet dataset stub --reference DIR --query DIR --out FILE.yaml [--splits 70,10,20|none]
//                          [--eval-radius 25] [--positive-radius 10]
// seqmatchnet dataset db --reference DIR --query DIR --out OUT.db [--split train|val|test]
//                        [--name DATASET] [--eval-radius 25] [--positive-radius 10]
//
// A camera log to a traversal folder (data/route/): the frames kept, their UTM positions and
// sequence bounds (a ROS bag's or a video's frames written into the folder as image files); then,
// from two traversal folders of one route, an experiment file with train, val and test splits
// that train and eval take as it is (experiment/experiment_stub.h), or the authors' .db struct
// with its name and bound lists. One subcommand for each: what a run does never depends on which
// flags happen to be present.

#include <filesystem>
#include <functional>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/data_options.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/release/db_writer.h"
#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/route/ros_bag.h"
#include "seqmatchnet/data/route/route_builder.h"
#include "seqmatchnet/data/route/route_text.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/data/route/video_log.h"
#include "seqmatchnet/experiment/experiment_stub.h"

namespace seqmatchnet::cli {

namespace fs = std::filesystem;

namespace {

struct DatasetArgs {
  std::string images, positions, out, name, start_time;
  std::string bag;
  RosBagTopics topics;
  RouteOptions route;
  int utm_zone = 0;
  std::string reference, query;
  SplitName split = SplitName::kTest;  // db: whichSet
  ExperimentStubOptions stub;          // stub: splits and radii (db: the radii)
};

// The frames of the source as route candidates: images by their listed name (the CSV's image
// column matches the file name), video frames with their time on the track's clock and the
// file in the folder's frames/ that each becomes when kept (video_log.h).
std::vector<RouteFrame> candidate_frames(const DatasetArgs& a, bool video) {
  if (video) {
    double start = 0;
    if (!a.start_time.empty() && !parse_number(a.start_time, &start)) start = parse_iso8601(a.start_time, "--start-time");
    return video_candidates(a.images, traversal_frames_folder(a.out), start);
  }
  std::vector<RouteFrame> out;
  for (const FrameRef& f : open_image_source(a.images).frames) out.push_back({f.file, fs::path(f.file).filename().string()});
  return out;
}

GpsTrack read_track(const DatasetArgs& a, const std::vector<RouteFrame>& frames, bool video) {
  if (a.positions.empty()) {
    if (video) throw UserError(a.images + ": a video's frames carry no EXIF: give --positions (a CSV or GPX track)");
    std::vector<std::string> files;
    for (const RouteFrame& f : frames) files.push_back(f.file);
    return read_exif_track(files, a.utm_zone);
  }
  const std::string ext = fs::path(a.positions).extension().string();
  if (ext == ".gpx") return read_gpx_track(a.positions, a.utm_zone);
  if (ext == ".csv" || ext == ".txt") return read_csv_track(a.positions, a.utm_zone);
  throw UserError("--positions: " + a.positions + ": expected a .csv or .gpx track");
}

std::string traversal_name(const DatasetArgs& a) {
  return a.name.empty() ? fs::path(a.out).lexically_normal().filename().string() : a.name;
}

void print_built(const DatasetArgs& a, const BuiltRoute& route, const GpsTrack& track, const std::vector<RouteFrame>& frames) {
  std::cout << fmt::format("{}: {} frames in {} sequences ({} of {} dropped), {}\n", a.out, route.frames.size(),
                           sequence_count(route.seq_bounds),
                           route.dropped_unmatched + route.dropped_outside_track + route.dropped_spacing, frames.size(),
                           track.projected ? fmt::format("UTM zone {}{}", track.zone, track.north ? "N" : "S")
                                           : std::string("x, y metres"));
}

int run_build(const DatasetArgs& a) {
  if (a.out.empty()) throw UserError("--out: expected the traversal folder to write");
  a.route.check("--route");
  const bool video = open_image_source(a.images).kind == ImageSourceKind::kVideo;
  const std::vector<RouteFrame> frames = candidate_frames(a, video);
  const GpsTrack track = read_track(a, frames, video);
  const BuiltRoute route = build_route(frames, track, a.route);
  std::vector<std::string> sources;
  if (!a.positions.empty()) sources.push_back(a.positions);
  if (fs::is_regular_file(a.images)) sources.push_back(a.images);  // a list or a video
  std::function<void()> write_frames;  // a video's kept frames become files in frames/
  if (video) write_frames = [&] { write_video_frames(a.images, route.frames); };
  write_traversal_folder(a.out, traversal_name(a), route, track, sources, a.route, write_frames);
  print_built(a, route, track, frames);
  return 0;
}

// A ROS bag: the image topic's frames on the NavSatFix topic's track, by header stamp; the frames
// kept are written into the folder's frames/ (the bag is read and checked first).
int run_build_from_bag(const DatasetArgs& a) {
  if (a.out.empty()) throw UserError("--out: expected the traversal folder to write");
  a.route.check("--route");
  const RosBagLog log = read_ros_bag_log(a.bag, a.topics, a.utm_zone);
  const std::string frames_dir = traversal_frames_folder(a.out);
  const std::vector<RouteFrame> frames = ros_bag_candidates(log, frames_dir);
  const BuiltRoute route = build_route(frames, log.track, a.route);
  if (log.fixes_without_position > 0) {
    spdlog::info("{}: {} {} messages without a position (status NO_FIX or NaN) skipped", a.bag,
                 log.fixes_without_position, a.topics.gps_topic);
  }
  write_traversal_folder(a.out, traversal_name(a), route, log.track, {a.bag}, a.route,
                         [&] { write_ros_bag_frames(log, frames_dir, route.frames); });
  print_built(a, route, log.track, frames);
  return 0;
}

TraversalFolder folder_option(const std::string& dir, const char* option) {
  if (dir.empty()) {
    throw UserError(std::string(option) + ": expected a traversal folder (written by `seqmatchnet dataset images` or `bag`)");
  }
  return read_traversal_folder(dir);
}

int run_config_stub(const DatasetArgs& a) {
  if (a.out.empty()) throw UserError("--out: expected the experiment file to write (FILE.yaml)");
  const TraversalFolder r = folder_option(a.reference, "--reference"), q = folder_option(a.query, "--query");
  const ExperimentStub stub = experiment_stub(r, q, a.stub);
  write_text_file(a.out, stub.yaml);
  if (stub.splits) {
    std::cout << fmt::format("splits by distance along {} ({:.0f} m, gaps of {:g} m), reference + query frames:", r.dir,
                             stub.splits->route_metres, stub.splits->gap_metres);
    const std::pair<const char*, const RouteSplit*> parts[] = {{"train", &stub.splits->train}, {"val", &stub.splits->val},
                                                               {"test", &stub.splits->test}};
    for (const auto& [name, split] : parts) {
      if (!split->reference.empty()) {
        std::cout << fmt::format(" {} {} + {} ({:.0f}-{:.0f} m)", name, split->reference_frames, split->query_frames,
                                 split->from_metres, split->to_metres);
      }
    }
    std::cout << "\n";
  } else {
    std::cout << "no splits (--splits none): every frame trains, validates and tests\n";
  }
  std::cout << fmt::format("wrote {}: `seqmatchnet train {}`\n", a.out, a.out);
  return 0;
}

int run_release_db(const DatasetArgs& a) {
  if (a.out.empty()) throw UserError("--out: expected the .db file to write");
  const TraversalFolder r = folder_option(a.reference, "--reference"), q = folder_option(a.query, "--query");
  const std::string dataset = a.name.empty() ? q.name : a.name;
  const std::string split = choice_name(a.split);
  const DbStruct db = make_db_struct(r, q, split, dataset, a.stub.eval_radius, a.stub.positive_radius);  // checks first
  if (!fs::path(a.out).parent_path().empty()) fs::create_directories(fs::path(a.out).parent_path());
  write_db_struct(a.out, db);
  const std::string side = fs::path(a.out).parent_path().string();
  write_release_side_files(side.empty() ? "." : side, dataset, r, q);
  std::cout << fmt::format("wrote {} ({} set: {} database and {} query images) and its imageNamesFiles/ and "
                           "seqBoundsFiles/ beside it\n",
                           a.out, split, r.frames, q.frames);
  return 0;
}

// --out and the route options, which `images` and `bag` share.
void add_route_options(CLI::App* cmd, DatasetArgs& a) {
  cmd->add_option("--out", a.out, "The traversal folder to write")->required();
  cmd->add_option("--name", a.name, "The traversal's name (default: the --out folder's)");
  cmd->add_option("--every-metres", a.route.every_metres, "Keep a frame only this far from the last one kept (0: all)");
  cmd->add_option("--gap-seconds", a.route.gap_seconds, "A time gap above this starts a new sequence (0: off)");
  cmd->add_option("--jump-metres", a.route.jump_metres, "A jump above this between kept frames starts a new sequence (0: off)");
  cmd->add_option("--utm-zone", a.utm_zone, "UTM zone 1-60 for every fix (default: the first fix's)")->check(CLI::Range(0, 60));
}

// --reference, --query and the radii, which `stub` and `db` share.
void add_folder_pair_options(CLI::App* cmd, DatasetArgs& a) {
  cmd->add_option("--reference", a.reference, "Traversal folder: the map (database)")->required();
  cmd->add_option("--query", a.query, "Traversal folder: the drive to localise")->required();
  cmd->add_option("--eval-radius", a.stub.eval_radius, "Metres: a match within this localises (posDistThr; default 25)");
  cmd->add_option("--positive-radius", a.stub.positive_radius,
                  "Metres: training positives (nonTrivPosDistSqThr = r^2; default 10)");
}

}  // namespace

void add_dataset_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* cmd = root.add_subcommand(
      "dataset", "A camera log to a traversal folder (images or a video with a GPS track or EXIF: `images`; a ROS bag: "
                 "`bag`); two folders to an experiment file (`stub`) or the authors' .db struct (`db`)");
  cmd->require_subcommand(1);

  CLI::App* images = cmd->add_subcommand("images", "Frames (a folder, a .txt list or a video) and a GPS track to a traversal folder");
  images->add_option("--images", a->images, "A folder, a .txt list or a video: the drive's frames")->required();
  images->add_option("--positions", a->positions,
                     "A CSV (x,y metres or lat,lon degrees; optional t and image columns) or a GPX track; none: the "
                     "images' EXIF GPS");
  images->add_option("--start-time", a->start_time, "A video's frame 0 on the track's clock: ISO 8601 or seconds (default 0)");
  add_route_options(images, *a);
  images->callback([a, selected] { *selected = [a] { return run_build(*a); }; });

  CLI::App* bag = cmd->add_subcommand("bag", "A ROS 1 bag's image and NavSatFix topics to a traversal folder");
  bag->add_option("--bag", a->bag, "A ROS 1 bag holding the frames and the GPS track")->required();
  bag->add_option("--image-topic", a->topics.image_topic, "The sensor_msgs/Image or CompressedImage topic")->required();
  bag->add_option("--gps-topic", a->topics.gps_topic, "The sensor_msgs/NavSatFix topic")->required();
  add_route_options(bag, *a);
  bag->callback([a, selected] { *selected = [a] { return run_build_from_bag(*a); }; });

  CLI::App* stub = cmd->add_subcommand("stub", "An experiment file for two traversal folders, with train, val and test splits");
  add_folder_pair_options(stub, *a);
  stub->add_option("--out", a->out, "The experiment file to write (FILE.yaml)")->required();
  stub->add_option("--splits", a->stub.splits,
                   "Train, val and test as percentages of the route's length (default 70,10,20; a gap of "
                   "--positive-radius before val and test), or none (every frame in every split)");
  stub->callback([a, selected] { *selected = [a] { return run_config_stub(*a); }; });

  CLI::App* db = cmd->add_subcommand("db", "The authors' dbStruct .db (and its names and bounds files) for two traversal folders");
  add_folder_pair_options(db, *a);
  db->add_option("--out", a->out, "The .db file to write")->required();
  db->add_option("--name", a->name, "The dataset's name (default: the query folder's)");
  add_choice_option(db, "--split", a->split, "whichSet");
  db->callback([a, selected] { *selected = [a] { return run_release_db(*a); }; });
}

}  // namespace seqmatchnet::cli
