// End to end on real data: the Nordland thumbnails of data/nordland-64x32 (summer reference,
// winter query, patch-normalised 2048-D descriptors derived from the pixels).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <unistd.h>

#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

TEST(Nordland, TrainedBeatsRawDescriptorsAtL5) {
  const fs::path run = fs::temp_directory_path() / ("seqmatchnet_nordland_" + std::to_string(::getpid()));
  const fs::path cwd = fs::current_path();
  fs::current_path(SEQMATCHNET_SOURCE_DIR);  // the config's paths are relative to the repository
  ExperimentOptions o = load_experiment("configs/nordland-64x32.yaml", {"train.epochs=3"});
  const Dataset data = load_dataset(o.data);
  fs::current_path(cwd);
  configure_threads(0);
  TrainerInputs in;
  in.data = &data;
  in.model = o.model;
  in.train = o.train;
  in.eval = o.eval;
  in.seed = static_cast<uint64_t>(o.seed);
  in.run_dir = run.string();
  const TrainReport report = train_model(in);
  fs::remove_all(run);
  ASSERT_TRUE(report.test && report.raw_sequence_test);
  std::printf("Nordland test: raw L=1 %s\n  raw L=5 %s\n  trained L=5 %s\n", report.raw_single_test->summary().c_str(),
              report.raw_sequence_test->summary().c_str(), report.test->summary().c_str());
  EXPECT_GT(report.test->at(1), report.raw_sequence_test->at(1) + 0.02);
  EXPECT_GE(report.test->at(5), report.raw_sequence_test->at(5));
}

}  // namespace
}  // namespace seqmatchnet
