// seqmatchnet dataset --images DIR|LIST|VIDEO [--positions FILE.csv|FILE.gpx] --out DIR
//                     [--every-metres M] [--gap-seconds S] [--jump-metres J] [--name NAME]
//                     [--utm-zone Z] [--start-time T]
// seqmatchnet dataset --bag FILE.bag --image-topic T --gps-topic G --out DIR [the route options above]
// seqmatchnet dataset --config-stub FILE.yaml --reference DIR --query DIR [--splits 70,10,20|none]
// seqmatchnet dataset --release-db OUT.db --reference DIR --query DIR [--split train|val|test]
//                     [--name DATASET] [--eval-radius 25] [--positive-radius 10]
//
// A camera log to a traversal folder (data/route/): the frames kept, their UTM positions and
// sequence bounds (a ROS bag's or a video's frames written into the folder as image files); then,
// from two traversal folders of one route, an experiment file with train, val and test splits
// that train and eval take as it is, or the authors' .db struct with its name and bound lists.

#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/release/db_writer.h"
#include "seqmatchnet/data/route/route_builder.h"
#include "seqmatchnet/data/route/ros_bag.h"
#include "seqmatchnet/data/route/route_splits.h"
#include "seqmatchnet/data/route/route_text.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/data/route/video_log.h"

namespace seqmatchnet::cli {

namespace fs = std::filesystem;

namespace {

struct DatasetArgs {
  std::string images, positions, out, name, start_time;
  std::string bag;
  RosBagTopics topics;
  RouteOptions route;
  int utm_zone = 0;
  std::string config_stub, release_db, reference, query, split = "test";
  std::string splits = "70,10,20";  // --config-stub: train, val, test percentages of the route, or "none"
  double eval_radius = 25, positive_radius = 10;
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
  if (!a.images.empty() || !a.positions.empty()) {
    throw UserError("--bag: the bag holds the frames and the track; give it without --images and --positions");
  }
  if (!a.start_time.empty()) throw UserError("--start-time: a bag's frames carry their own stamps; give it only with a video");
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
  if (dir.empty()) throw UserError(std::string(option) + ": expected a traversal folder (written by `seqmatchnet dataset --out`)");
  return read_traversal_folder(dir);
}

// The stub's L (train.seq_len, eval.seq_len): every split must hold a window of it.
constexpr int64_t kStubSeqLen = 5;

// "[b0, e0, b1, e1]" for YAML.
std::string ranges_yaml(const std::vector<int64_t>& ranges) {
  return "[" + fmt::format("{}", fmt::join(ranges, ", ")) + "]";
}

// data.splits of the stub, with a comment that says how they were cut; "" without splits.
std::string splits_yaml(const std::optional<RouteSplits>& s, const std::string& reference_dir) {
  if (!s) {
    return "  # No splits (--splits none): train, validation and test all use every frame, and best.pt is\n"
           "  # the last epoch. Set data.splits to hold frames out.\n";
  }
  std::string out = fmt::format(
      "  # Cut by distance along {} ({:.0f} m; dataset --splits): frame ranges [begin, end) of\n"
      "  # each traversal, a gap of {:g} m (the positive radius) before val and before test; a query\n"
      "  # frame is in the split of its nearest reference frame, and in none where another split's\n"
      "  # frames are within that gap of it. Change them here as you like.\n"
      "  splits:\n",
      reference_dir, s->route_metres, s->gap_metres);
  const std::pair<const char*, const RouteSplit*> parts[] = {{"train", &s->train}, {"val", &s->val}, {"test", &s->test}};
  for (const auto& [name, split] : parts) {
    if (split->reference.empty()) continue;
    out += fmt::format("    {}: {{reference: {}, query: {}}}  # {:.0f}-{:.0f} m\n", name, ranges_yaml(split->reference),
                       ranges_yaml(split->query), split->from_metres, split->to_metres);
  }
  return out;
}

// An experiment on the two folders that train and eval take as it is: images described by
// patchnorm, the splits `splits` says, the authors' radii in metres.
std::string config_stub_text(const DatasetArgs& a, const TraversalFolder& r, const TraversalFolder& q,
                             const std::optional<RouteSplits>& splits) {
  make_db_struct(r, q, "train", "stub", a.eval_radius, a.positive_radius);  // the same checks: one zone
  const auto rel = [&](const std::string& dir) {
    return fs::path(dir).lexically_normal().string();
  };
  return fmt::format(
      "# Written by `seqmatchnet dataset --config-stub`: {} (reference) against {} (query).\n"
      "# Paths are as given to the command (relative to where it ran). Radii in metres, as the\n"
      "# authors' (10 m training positives, 25 m localisation).\n"
      "name: {}\n"
      "data:\n"
      "  source: files\n"
      "  reference: {{traversal: {}}}\n"
      "  query: {{traversal: {}}}\n"
      "  describe: {{method: patchnorm, size: [64, 32]}}\n"
      "  radius: {{eval: {}, train_positive: {}, train_negative: {}}}\n"
      "{}"
      "train: {{seq_len: {}, epochs: 5, optimizer: adam, lr: 0.0001, weight_decay: 0}}\n"
      "eval: {{seq_len: {}}}\n",
      rel(r.dir), rel(q.dir), r.name + "-" + q.name, rel(r.dir), rel(q.dir), a.eval_radius, a.positive_radius,
      a.eval_radius, splits_yaml(splits, rel(r.dir)), kStubSeqLen, kStubSeqLen);
}

int run_config_stub(const DatasetArgs& a) {
  const TraversalFolder r = folder_option(a.reference, "--reference"), q = folder_option(a.query, "--query");
  std::optional<RouteSplits> splits;
  if (a.splits != "none") {
    splits = split_by_distance(read_traversal_positions(r), read_traversal_positions(q),
                               parse_split_shares(a.splits, "--splits"), a.positive_radius, kStubSeqLen,
                               fs::path(r.dir).lexically_normal().string() + "/",
                               fs::path(q.dir).lexically_normal().string() + "/");
  }
  write_text_file(a.config_stub, config_stub_text(a, r, q, splits));
  if (splits) {
    std::cout << fmt::format("splits by distance along {} ({:.0f} m, gaps of {:g} m), reference + query frames:", r.dir,
                             splits->route_metres, splits->gap_metres);
    const std::pair<const char*, const RouteSplit*> parts[] = {{"train", &splits->train}, {"val", &splits->val},
                                                               {"test", &splits->test}};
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
  std::cout << fmt::format("wrote {}: `seqmatchnet train {}`\n", a.config_stub, a.config_stub);
  return 0;
}

int run_release_db(const DatasetArgs& a) {
  const TraversalFolder r = folder_option(a.reference, "--reference"), q = folder_option(a.query, "--query");
  if (a.split != "train" && a.split != "val" && a.split != "test") {
    throw UserError("--split: expected train, val or test, got '" + a.split + "'");
  }
  const std::string dataset = a.name.empty() ? q.name : a.name;
  const DbStruct db = make_db_struct(r, q, a.split, dataset, a.eval_radius, a.positive_radius);  // checks first
  if (!fs::path(a.release_db).parent_path().empty()) fs::create_directories(fs::path(a.release_db).parent_path());
  write_db_struct(a.release_db, db);
  const std::string side = fs::path(a.release_db).parent_path().string();
  write_release_side_files(side.empty() ? "." : side, dataset, r, q);
  std::cout << fmt::format("wrote {} ({} set: {} database and {} query images) and its imageNamesFiles/ and "
                           "seqBoundsFiles/ beside it\n",
                           a.release_db, a.split, r.frames, q.frames);
  return 0;
}

int run_dataset(const DatasetArgs& a) {
  if (!a.config_stub.empty() && !a.release_db.empty()) throw UserError("--config-stub and --release-db: give one of them");
  if (!a.bag.empty() && (!a.config_stub.empty() || !a.release_db.empty())) {
    throw UserError("--bag: builds one traversal folder (with --out); --config-stub and --release-db take two folders");
  }
  if (!a.config_stub.empty()) return run_config_stub(a);
  if (!a.release_db.empty()) return run_release_db(a);
  if (!a.bag.empty()) return run_build_from_bag(a);
  if (!a.topics.image_topic.empty() || !a.topics.gps_topic.empty()) {
    throw UserError("--image-topic / --gps-topic: name topics of a ROS bag; give the bag with --bag");
  }
  if (a.images.empty()) {
    throw UserError("--images: expected a folder, a .txt list or a video, or --bag (or --config-stub / --release-db)");
  }
  return run_build(a);
}

}  // namespace

void add_dataset_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* cmd = root.add_subcommand(
      "dataset", "A camera log (images or a video with a GPS track or EXIF, or a ROS bag) to a traversal folder; two folders to an "
                 "experiment file or the authors' .db struct");
  cmd->add_option("--images", a->images, "A folder, a .txt list or a video: the drive's frames");
  cmd->add_option("--positions", a->positions,
                  "A CSV (x,y metres or lat,lon degrees; optional t and image columns) or a GPX track; none: the "
                  "images' EXIF GPS");
  cmd->add_option("--bag", a->bag, "A ROS 1 bag holding the frames and the GPS track (with --image-topic, --gps-topic)");
  cmd->add_option("--image-topic", a->topics.image_topic, "--bag: the sensor_msgs/Image or CompressedImage topic");
  cmd->add_option("--gps-topic", a->topics.gps_topic, "--bag: the sensor_msgs/NavSatFix topic");
  cmd->add_option("--out", a->out, "The traversal folder to write");
  cmd->add_option("--name", a->name, "The traversal's name (default: the --out folder's); with --release-db the dataset's");
  cmd->add_option("--every-metres", a->route.every_metres, "Keep a frame only this far from the last one kept (0: all)");
  cmd->add_option("--gap-seconds", a->route.gap_seconds, "A time gap above this starts a new sequence (0: off)");
  cmd->add_option("--jump-metres", a->route.jump_metres, "A jump above this between kept frames starts a new sequence (0: off)");
  cmd->add_option("--utm-zone", a->utm_zone, "UTM zone 1-60 for every fix (default: the first fix's)")->check(CLI::Range(0, 60));
  cmd->add_option("--start-time", a->start_time, "A video's frame 0 on the track's clock: ISO 8601 or seconds (default 0)");
  cmd->add_option("--config-stub", a->config_stub, "Write an experiment file for --reference and --query");
  cmd->add_option("--release-db", a->release_db, "Write the authors' dbStruct .db for --reference and --query");
  cmd->add_option("--reference", a->reference, "Traversal folder: the map (database)");
  cmd->add_option("--query", a->query, "Traversal folder: the drive to localise");
  cmd->add_option("--split", a->split, "--release-db: whichSet, train | val | test (default test)");
  cmd->add_option("--splits", a->splits,
                  "--config-stub: train, val and test as percentages of the route's length (default 70,10,20; a gap "
                  "of --positive-radius before val and test), or none (every frame in every split)");
  cmd->add_option("--eval-radius", a->eval_radius, "Metres: a match within this localises (posDistThr; default 25)");
  cmd->add_option("--positive-radius", a->positive_radius, "Metres: training positives (nonTrivPosDistSqThr = r^2; default 10)");
  cmd->callback([a, selected] { *selected = [a] { return run_dataset(*a); }; });
}

}  // namespace seqmatchnet::cli
