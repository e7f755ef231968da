#include "seqmatchnet/train/objective.h"

#include <fmt/format.h>

#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/train/loss.h"
#include "seqmatchnet/train/sequence_training.h"

namespace seqmatchnet {

namespace {

// Frame embeddings matched by sequence matching: Eq. 2 on Eq. 3, mining by train.mining.
class SequenceMatchingObjective : public TrainingObjective {
 public:
  SequenceMatchingObjective(FrameEncoder model, const TrainingSet& set, const TrainOptions& o,
                            const torch::Device& device, uint64_t seed)
      : model_(std::move(model)), set_(set), o_(o), device_(device), seed_(seed) {}

  torch::Tensor batch_loss(const std::vector<Triplet>& batch, int64_t epoch) override {
    return seqmatchnet::batch_loss(model_, set_, batch, o_.loss, o_.hinge_margin(), device_, o_.velocities,
                                   StepFrames{o_.frames_per_pass, &o_.augment, seed_, epoch});
  }

  std::vector<Triplet> mine(DataParallel& parallel, NegativeMiner& miner, const std::vector<int64_t>& chunk,
                            int64_t epoch, MiningStats* stats) override {
    return parallel.mine_chunk(miner, set_, model_, chunk, epoch, device_, stats);
  }

  std::string description() const override {
    return fmt::format("loss {}, mining {}", choice_name(o_.loss), choice_name(o_.mining));
  }

 private:
  FrameEncoder model_;
  const TrainingSet& set_;
  const TrainOptions& o_;
  torch::Device device_;
  uint64_t seed_;
};

// One descriptor per window: the Euclidean triplet loss and mining distances of SeqNet.
class WindowDescriptorObjective : public TrainingObjective {
 public:
  WindowDescriptorObjective(SequenceDescriptor model, const TrainingSet& set, const TrainOptions& o,
                            const torch::Device& device)
      : model_(std::move(model)), set_(set), o_(o), device_(device) {}

  torch::Tensor batch_loss(const std::vector<Triplet>& batch, int64_t /*epoch*/) override {
    return sequence_batch_loss(model_, set_, batch, o_.hinge_margin(), device_);
  }

  std::vector<Triplet> mine(DataParallel& parallel, NegativeMiner& miner, const std::vector<int64_t>& chunk,
                            int64_t epoch, MiningStats* stats) override {
    return parallel.mine_all(miner, set_, chunk, sequence_mining_distances(model_, set_, chunk, device_), epoch, stats);
  }

  std::string description() const override {
    return fmt::format("a {} (w = {}): triplet loss and mining on its descriptors (Euclidean)",
                       choice_name(model_->kind()), model_->kernel_size());
  }

 private:
  SequenceDescriptor model_;
  const TrainingSet& set_;
  const TrainOptions& o_;
  torch::Device device_;
};

}  // namespace

std::unique_ptr<TrainingObjective> make_training_objective(const Model& model, const TrainingSet& set,
                                                           const TrainOptions& options, const torch::Device& device,
                                                           uint64_t seed) {
  // A window model trains on its window descriptors even when it is later matched frame by
  // frame (S1, a window of one): the authors' SeqNet release trains both so.
  if (const SequenceDescriptor windows = as_sequence_descriptor(model)) {
    return std::make_unique<WindowDescriptorObjective>(windows, set, options, device);
  }
  return std::make_unique<SequenceMatchingObjective>(as_frame_encoder(model), set, options, device, seed);
}

}  // namespace seqmatchnet
