// localize_descriptors MODEL.pt REFERENCE.npy QUERY.npy [REFERENCE_BOUNDS.npy [QUERY_BOUNDS.npy]]
//
// What a robot's loop does with seqmatchnet's library: load an exported transform (verified
// against its checksums), embed the map once, then take the query's descriptors one frame at a
// time, in arrival order, and localise each at once with the trailing window of the seq_len frames
// up to it (the paper's test-time mode; `seqmatchnet match --online` gives the same numbers).
// A query sequence bound (QUERY_BOUNDS.npy, [M, 2] [start, end) per frame) restarts the window,
// as a gap in the camera's frames would.
//
// Prints one CSV row per query frame: frame, the best reference frame, its sequence distance
// (9 significant digits: the float32 exactly) and the window's length. Bad input: one line on
// stderr, exit code 2.

#include <cstdio>
#include <exception>
#include <string>

#include <torch/torch.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/model/export.h"

namespace {

// Descriptors [N, D] and, optionally, their sequence bounds [N, 2] (none: one sequence).
seqmatchnet::Traversal read_traversal(const std::string& name, const std::string& descriptors,
                                      const std::string& bounds) {
  seqmatchnet::TraversalFilesOptions files;
  files.descriptors = descriptors;
  files.seq_bounds = bounds;
  return seqmatchnet::load_traversal_files(name, files);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || argc > 6) {
    std::fprintf(stderr, "usage: %s MODEL.pt REFERENCE.npy QUERY.npy [REFERENCE_BOUNDS.npy [QUERY_BOUNDS.npy]]\n",
                 argv[0]);
    return seqmatchnet::kUserErrorExitCode;
  }
  try {
    const seqmatchnet::TorchScriptTransform model(argv[1]);
    const seqmatchnet::Traversal reference = read_traversal("reference", argv[2], argc > 4 ? argv[4] : "");
    const seqmatchnet::Traversal query = read_traversal("query", argv[3], argc > 5 ? argv[5] : "");
    const torch::NoGradGuard no_grad;
    seqmatchnet::OnlineLocalizer localizer(model.embed(reference.descriptors), reference.seq_bounds, model.seq_len());
    // A recorded drive is embedded in one pass; a camera's frames would each go through
    // model.embed as a [1, D] row when they arrive.
    const torch::Tensor frames = model.embed(query.descriptors);
    const auto bounds = query.seq_bounds.accessor<int64_t, 2>();
    std::printf("frame,reference,distance,window\n");
    for (int64_t t = 0; t < query.size(); ++t) {
      if (t > 0 && bounds[t][0] == t) localizer.reset();  // a new query sequence starts here
      const seqmatchnet::OnlineMatch match = localizer.localize(frames[t], /*k=*/1);
      std::printf("%lld,%lld,%.9g,%lld\n", static_cast<long long>(t),
                  static_cast<long long>(match.indices[0].item<int64_t>()), match.distances[0].item<float>(),
                  static_cast<long long>(match.window));
    }
  } catch (const seqmatchnet::UserError& e) {
    std::fprintf(stderr, "localize_descriptors: error: %s\n", e.what());
    return seqmatchnet::kUserErrorExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "localize_descriptors: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
