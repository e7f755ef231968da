#pragma once
// How a model learns, chosen once by its family (a frame encoder or a sequence descriptor), so
// that the trainer, its resume and its data-parallel steps hold one Model and never ask its kind:
//   sequence matching    (transform, cnn, image_model): the triplet loss of Eq. 2
//                        on the sequence distance of Eq. 3 (loss.h), hard negatives mined by
//                        train.mining over the frames' embeddings, sharded over the ranks
//                        (mining.h, data_parallel.h: mine_chunk);
//   window descriptors   (SeqNet S_L, S1 too): the Euclidean triplet loss on one descriptor per window
//                        and mining by the same distance, as the authors' SeqNet release
//                        trains (sequence_training.h; data_parallel.h: mine_all).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/model/model.h"
#include "seqmatchnet/train/data_parallel.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/train_options.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

class TrainingObjective {
 public:
  virtual ~TrainingObjective() = default;

  // The loss of a batch of mined triplets under the model (a scalar with a graph to its
  // parameters), for DataParallel::step; `epoch` keys the augmentation of image models.
  virtual torch::Tensor batch_loss(const std::vector<Triplet>& batch, int64_t epoch) = 0;

  // The triplets of the queries `chunk` (indices into set.queries) at a cache refresh, the same
  // on every rank of `parallel`; mined and skipped counts into *stats.
  virtual std::vector<Triplet> mine(DataParallel& parallel, NegativeMiner& miner, const std::vector<int64_t>& chunk,
                                    int64_t epoch, MiningStats* stats) = 0;

  // What the log says it trains with: "loss seqmatch, mining seqmatch", or the descriptors'.
  virtual std::string description() const = 0;
};

// The objective for `model` (not empty) on `set`, as train.* says, on `device`; `seed` keys the
// augmentation. `set` and `options` must outlive it.
std::unique_ptr<TrainingObjective> make_training_objective(const Model& model, const TrainingSet& set,
                                                           const TrainOptions& options, const torch::Device& device,
                                                           uint64_t seed);

}  // namespace seqmatchnet
