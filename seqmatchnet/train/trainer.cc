#include "seqmatchnet/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/eval/evaluate_model.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/model/model_factory.h"
#include "seqmatchnet/train/best_epoch.h"
#include "seqmatchnet/train/data_parallel.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/objective.h"
#include "seqmatchnet/train/training_set.h"
#include "seqmatchnet/train/triplet_tensor.h"

namespace seqmatchnet {

nlohmann::json TrainReport::to_json() const {
  nlohmann::json j;
  j["history"] = history;
  j["best"] = {{"epoch", best_epoch}};
  if (best_score) {
    j["best"]["metric"] = kBestEpochMetric;
    j["best"]["score"] = best_score->pr_auc;
    j["best"]["mean_margin"] = best_score->mean_margin;
    j["best"]["rule"] = kBestEpochRule;
  } else {
    j["best"]["metric"] = "last_epoch";
    j["best"]["rule"] = "no val split: the last epoch";
  }
  if (val) j["val"] = val->to_json();
  if (test) j["test"] = test->to_json();
  nlohmann::json baseline = nlohmann::json::object();
  if (raw_single_test) baseline["single_frame"] = raw_single_test->to_json();
  if (raw_sequence_test) baseline["sequence"] = raw_sequence_test->to_json();
  j["raw_baseline"] = baseline;
  j["seconds_per_epoch"] = seconds_per_epoch;
  j["precision"] = precision;
  j["stopped_early"] = stopped_early;
  return j;
}

namespace {

std::unique_ptr<torch::optim::Optimizer> make_optimizer(const TrainOptions& o, const std::vector<torch::Tensor>& parameters) {
  if (o.optimizer == OptimizerKind::kAdam) {
    return std::make_unique<torch::optim::Adam>(parameters, torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  }
  return std::make_unique<torch::optim::SGD>(
      parameters, torch::optim::SGDOptions(o.lr).momentum(o.momentum).weight_decay(o.weight_decay));
}

// Recall of the model being trained, as eval retrieves with it (eval/evaluate_model.h). In a
// data-parallel job every rank calls it with the same model and retrieves its share of the
// queries (eval/shared_retrieval.h); all get the whole report.
RecallReport evaluate_trained(const Model& model, const SplitData& split, const TrainerInputs& in) {
  return evaluate_model(model, split, in.eval, in.data->options.radius.eval, in.device, in.match, in.comm);
}

void set_learning_rate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

std::vector<int64_t> tensor_to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kInt64).contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

// Where an epoch stands: its query order, the chunk being trained and its triplets, and the
// running sums. Saved in last.pt when a stop request interrupts the epoch.
struct EpochPosition {
  std::vector<int64_t> order;     // indices into TrainingSet::queries, shuffled
  size_t chunk_start = 0;         // first entry of `order` in the current chunk
  bool chunk_mined = false;       // `triplets` belong to the chunk at chunk_start
  std::vector<Triplet> triplets;  // the current chunk's, when mined
  size_t next_batch = 0;          // first triplet of the next step
  double loss_sum = 0;
  int64_t steps = 0, mined = 0, skipped = 0;
  double seconds = 0;             // time spent in this epoch before an interruption

  void save(CheckpointState* s) const {
    s->epoch_order = torch::tensor(order, torch::kInt64);
    s->chunk_triplets = flatten_triplets(triplets);
    s->epoch_position_json = nlohmann::json{{"chunk_start", chunk_start}, {"chunk_mined", chunk_mined},
                                            {"next_batch", next_batch},   {"loss_sum", loss_sum},
                                            {"steps", steps},             {"mined", mined},
                                            {"skipped", skipped},         {"seconds", seconds}}
                                 .dump();
  }
  static EpochPosition load(const CheckpointState& s) {
    EpochPosition p;
    const nlohmann::json j = nlohmann::json::parse(s.epoch_position_json);
    p.order = tensor_to_vector(s.epoch_order);
    p.chunk_start = j.at("chunk_start").get<size_t>();
    p.chunk_mined = j.at("chunk_mined").get<bool>();
    p.triplets = unflatten_triplets(s.chunk_triplets);
    p.next_batch = j.at("next_batch").get<size_t>();
    p.loss_sum = j.at("loss_sum").get<double>();
    p.steps = j.at("steps").get<int64_t>();
    p.mined = j.at("mined").get<int64_t>();
    p.skipped = j.at("skipped").get<int64_t>();
    p.seconds = j.at("seconds").get<double>();
    return p;
  }
};

// How an epoch's end goes on.
enum class EpochOutcome { kContinue = 0, kPatience = 1, kStopRequest = 2 };

struct Splits {
  SplitData train;
  std::optional<SplitData> val, test;
};

Splits select_splits(const TrainerInputs& in) {
  return {*select_split(*in.data, SplitName::kTrain, /*whole_if_unset=*/true, in.train.seq_len),
          select_split(*in.data, SplitName::kVal, false, in.eval.seq_len),
          select_split(*in.data, SplitName::kTest, false, in.eval.seq_len)};
}

// One training run: the model, its optimiser and miner, the RNG and the checkpoint state.
class TrainingRun {
 public:
  TrainingRun(const TrainerInputs& in, const Splits& splits)
      : in_(in),
        o_(in.train),
        set_(make_training_set(splits.train.reference, splits.train.query, o_.seq_len,
                               in.data->options.radius.train_positive, in.data->options.radius.train_negative)),
        miner_(set_, o_, in.match.aggregation),
        parallel_(in.comm, in.seed) {
    if (set_.queries.empty()) {
      throw UserError("data.radius.train_positive: no training query has a reference frame within " +
                      fmt::format("{}", in.data->options.radius.train_positive) +
                      " (check positions, units and data.splits.train)");
    }
    require_trainable(in.model);
    const std::string checkpoints = (std::filesystem::path(in.run_dir) / "checkpoints").string();
    if (writer()) std::filesystem::create_directories(checkpoints);
    last_path_ = checkpoints + "/last.pt";
    best_path_ = checkpoints + "/best.pt";
    torch::manual_seed(in.seed);
    if (in.resume) {
      resume(splits.train.reference);
    } else {
      model_ = make_model(in.model, splits.train.reference, o_.seq_len);
      state_.seq_len = o_.seq_len;
      state_.optimizer = choice_name(o_.optimizer);
    }
    if (FrameEncoder frames = as_frame_encoder(model_)) frames->set_inference_chunk(o_.frames_per_pass);
    objective_ = make_training_objective(model_, set_, o_, in.device, in.seed);
    spdlog::info("training on {} of {} query frames ({} reference frames), L = {}, {}", set_.queries.size(),
                 splits.train.query.size(), splits.train.reference.size(), o_.seq_len, objective_->description());
    if (!in.provenance_json.empty()) state_.provenance_json = in.provenance_json;  // a resumed run records its resumption
    model_->to(in.device);
    parallel_.synchronise(model_->parameters());
    optimizer_ = make_optimizer(o_, trainable_parameters(*model_));
    if (in.resume) load_optimizer_state(last_path_, *optimizer_);
  }

  int64_t first_epoch() const { return state_.epoch + 1; }
  // The best epoch's validation score; nullopt without a val split.
  const std::optional<EpochScore>& best_score() const { return best_score_; }
  const std::string& best_path() const { return best_path_; }
  const CheckpointState& state() const { return state_; }
  nlohmann::json& history() { return history_; }

  // Phase 2. Trains epoch `epoch` from its start, or from where the resumed checkpoint stopped.
  // Returns false when a stop request ended it early (last.pt then holds the position).
  bool run_epoch(int64_t epoch, EpochPosition* position) {
    EpochPosition& p = *position;
    if (p.order.empty()) p.order = epoch_order(set_.queries.size(), in_.seed, epoch);
    set_learning_rate(*optimizer_, learning_rate(epoch));
    epoch_ = epoch;
    const auto start = std::chrono::steady_clock::now();
    Progress progress(fmt::format("epoch {}/{}", epoch, o_.epochs), static_cast<int64_t>(p.order.size()), "queries");
    progress.advance(static_cast<int64_t>(p.chunk_start));
    const size_t refresh = static_cast<size_t>(o_.cache_refresh), batch = static_cast<size_t>(o_.batch_size);
    for (; p.chunk_start < p.order.size(); p.chunk_start += refresh, p.chunk_mined = false, p.next_batch = 0) {
      const std::vector<int64_t> chunk(
          p.order.begin() + static_cast<std::ptrdiff_t>(p.chunk_start),
          p.order.begin() + static_cast<std::ptrdiff_t>(std::min(p.order.size(), p.chunk_start + refresh)));
      if (!p.chunk_mined) mine(epoch, chunk, &p);
      const auto done_in_chunk = [&](size_t upto) {  // progress counts the chunk's queries in proportion
        return static_cast<int64_t>(p.triplets.empty() ? 0 : chunk.size() * upto / p.triplets.size());
      };
      int64_t reported = done_in_chunk(p.next_batch);
      progress.advance(reported);
      model_->train();
      while (p.next_batch < p.triplets.size()) {
        const size_t end = std::min(p.triplets.size(), p.next_batch + batch);
        const StepResult result =
            parallel_.step(trainable_parameters(*model_), *optimizer_,
                           std::vector<Triplet>(p.triplets.begin() + static_cast<std::ptrdiff_t>(p.next_batch),
                                                p.triplets.begin() + static_cast<std::ptrdiff_t>(end)),
                           [this](const std::vector<Triplet>& t) { return objective_->batch_loss(t, epoch_); },
                           stop_requested());
        p.loss_sum += result.loss;
        ++p.steps;
        p.next_batch = end;
        progress.advance(done_in_chunk(end) - reported, fmt::format("loss {:.4f}", p.loss_sum / static_cast<double>(p.steps)));
        reported = done_in_chunk(end);
        const bool epoch_ends = end == p.triplets.size() && p.chunk_start + refresh >= p.order.size();
        if (result.stop && !epoch_ends) {  // every rank stops at the same step
          p.seconds += seconds_since(start);
          interrupt(epoch, p);
          return false;
        }
      }
      progress.advance(static_cast<int64_t>(chunk.size()) - reported);
    }
    p.seconds += seconds_since(start);
    progress.finish(fmt::format("loss {:.4f}", mean_loss(p)));
    return true;
  }

  // Phase 3. Validates epoch `epoch`, records it, and writes best.pt (when it is the best so far)
  // and last.pt; says whether training goes on. In a data-parallel job every rank validates its
  // share of the val queries (they hold the same model); rank 0 then records and checkpoints
  // alone while the others wait for its verdict.
  EpochOutcome validate_and_checkpoint(int64_t epoch, const EpochPosition& p, const std::optional<SplitData>& val) {
    const auto start = std::chrono::steady_clock::now();
    std::optional<RecallReport> recall;
    if (val) {
      model_->eval();
      recall = evaluate_trained(model_, *val, in_);
    }
    const std::string verdict_key = fmt::format("epoch-{}-verdict", epoch);
    if (!writer()) {
      return static_cast<EpochOutcome>(std::stoi(in_.comm->wait_for_rank0(verdict_key)));
    }
    const EpochOutcome outcome = record_and_checkpoint(epoch, p, recall, start);
    if (in_.comm) in_.comm->publish(verdict_key, std::to_string(static_cast<int>(outcome)));
    return outcome;
  }

  // The best epoch's model, on every rank: rank 0 reads best.pt; in a data-parallel job the
  // others take its parameters into their own model (training is over; they may not see the
  // run folder's disk).
  LoadedCheckpoint best_model() {
    LoadedCheckpoint best;
    if (writer()) {
      best = load_model(best_path_, in_.device);
    } else {
      best.model = model_;
      model_->eval();
    }
    if (parallel_.size() > 1) {
      in_.comm->wait_for_all("the read of best.pt");  // rank 0 reads it while the others wait
      parallel_.synchronise(best.model->parameters());
    }
    return best;
  }

  double seconds_per_epoch() const { return epochs_run_ > 0 ? seconds_ / static_cast<double>(epochs_run_) : 0.0; }

  // Where a resumed run stands inside its epoch (empty at a boundary).
  EpochPosition resumed_position() const { return state_.mid_epoch() ? EpochPosition::load(state_) : EpochPosition{}; }

  // Rank 0 of a data-parallel job, or the one process: writes checkpoints and reports.
  bool writer() const { return parallel_.rank() == 0; }

  std::string interrupted_at;

 private:
  // Rank 0's part of phase 3: the history entry (`recall`: the val report, when there is a val
  // split; `start`: when validation began), the best score, the checkpoints, the verdict.
  EpochOutcome record_and_checkpoint(int64_t epoch, const EpochPosition& p, const std::optional<RecallReport>& recall,
                                     std::chrono::steady_clock::time_point start) {
    nlohmann::json entry = {{"epoch", epoch}, {"loss", mean_loss(p)}, {"lr", learning_rate(epoch)},
                            {"triplets", p.mined},   {"skipped", p.skipped}};
    std::optional<EpochScore> score;  // without val, every epoch is the new best
    if (recall) {
      const RecallReport& v = *recall;
      entry["val"] = v.to_json()["recall"];
      score = epoch_score(epoch, v);
      entry["val_score"] = score->to_json();
      spdlog::info("epoch {}: loss {:.4f}, val {}, PR-AUC {:.4f}, mean margin {:.4f}", epoch, mean_loss(p), v.summary(),
                   score->pr_auc, score->mean_margin);
    } else {
      spdlog::info("epoch {}: loss {:.4f} ({} triplets, {} queries skipped)", epoch, mean_loss(p), p.mined, p.skipped);
    }
    entry["seconds"] = p.seconds + seconds_since(start);
    seconds_ += entry["seconds"].get<double>();
    ++epochs_run_;
    history_.push_back(entry);

    state_.epoch = epoch;
    if (!score || is_new_best(*score, best_score_)) {
      best_score_ = score;
      state_.best_score = score ? score->pr_auc : -1.0;
      state_.best_epoch = epoch;
      state_.stale_epochs = 0;
    } else {
      ++state_.stale_epochs;
    }
    EpochPosition boundary;  // empty: the checkpoint is at the end of an epoch
    fill_state(boundary);
    if (state_.best_epoch == epoch) save(best_path_);
    save(last_path_);
    if (o_.patience > 0 && state_.stale_epochs >= o_.patience) {
      spdlog::info("early stopping: no better val score ({}) for {} epochs", kBestEpochRule, o_.patience);
      return EpochOutcome::kPatience;
    }
    // A stop request that arrived during validation: last.pt is at the boundary.
    return stop_requested() && epoch < o_.epochs ? EpochOutcome::kStopRequest : EpochOutcome::kContinue;
  }

  void resume(const Traversal& train_reference) {
    LoadedCheckpoint loaded = load_checkpoint(last_path_);
    model_ = loaded.model;
    state_ = loaded.state;
    require_model_reads(model_, last_path_, train_reference, "the data");
    history_ = nlohmann::json::parse(state_.history_json);
    for (const nlohmann::json& entry : history_) {
      if (entry.value("epoch", int64_t{-1}) == state_.best_epoch) best_score_ = EpochScore::from_history_entry(entry);
    }
    if (!best_score_ && state_.best_score >= 0) {  // validated, but by a build that kept no scores in the history
      spdlog::warn("{}: its history has no val scores (an older build wrote it): the next epoch validated becomes "
                   "best.pt",
                   last_path_);
    }
    if (state_.negative_cache.defined()) miner_.import_cache(state_.negative_cache);
    if (state_.mid_epoch()) {
      const EpochPosition p = EpochPosition::load(state_);
      spdlog::info("resuming {} inside epoch {}, at query {} of {}", in_.run_dir, state_.epoch + 1, p.chunk_start,
                   p.order.size());
    } else {
      spdlog::info("resuming {} after epoch {}", in_.run_dir, state_.epoch);
    }
  }

  double learning_rate(int64_t epoch) const {
    return o_.lr * std::pow(o_.lr_gamma, static_cast<double>((epoch - 1) / o_.lr_step));
  }

  static double mean_loss(const EpochPosition& p) {
    return p.steps > 0 ? p.loss_sum / static_cast<double>(p.steps) : 0.0;
  }

  // The cache refresh: the training frames through the current model, triplets of the chunk
  // (shared among the ranks of a data-parallel job, data_parallel.h).
  void mine(int64_t epoch, const std::vector<int64_t>& chunk, EpochPosition* p) {
    model_->eval();
    MiningStats stats;
    p->triplets = objective_->mine(parallel_, miner_, chunk, epoch, &stats);
    p->mined += stats.mined;
    p->skipped += stats.skipped;
    p->chunk_mined = true;
    p->next_batch = 0;
  }

  void fill_state(const EpochPosition& p) {
    // Mining and the epoch order draw from RNGs keyed by (seed, epoch, query): no stream to save.
    state_.history_json = history_.dump();
    state_.negative_cache = miner_.export_cache();
    if (p.order.empty()) {
      state_.epoch_order = torch::Tensor();
      state_.chunk_triplets = torch::Tensor();
      state_.epoch_position_json.clear();
    } else {
      p.save(&state_);
    }
  }

  void save(const std::string& path) { save_checkpoint(path, model_, optimizer_.get(), state_); }

  void interrupt(int64_t epoch, const EpochPosition& p) {
    if (writer()) {
      fill_state(p);
      save(last_path_);
    }
    const size_t steps_in_chunk = (p.triplets.size() + static_cast<size_t>(o_.batch_size) - 1) / static_cast<size_t>(o_.batch_size);
    interrupted_at = fmt::format("epoch {}, query {} of {} (step {} of {} in its chunk)", epoch, p.chunk_start,
                                 p.order.size(), (p.next_batch + static_cast<size_t>(o_.batch_size) - 1) /
                                                     static_cast<size_t>(o_.batch_size), steps_in_chunk);
  }

  const TrainerInputs& in_;
  const TrainOptions& o_;
  TrainingSet set_;
  NegativeMiner miner_;
  DataParallel parallel_;
  Model model_{nullptr};
  std::unique_ptr<TrainingObjective> objective_;  // how model_ learns
  int64_t epoch_ = 0;                             // the epoch being trained (augmentation's key)
  std::unique_ptr<torch::optim::Optimizer> optimizer_;
  CheckpointState state_;
  std::optional<EpochScore> best_score_;  // state_.best_epoch's (best_epoch.h)
  nlohmann::json history_ = nlohmann::json::array();
  std::string last_path_, best_path_;
  double seconds_ = 0;
  int64_t epochs_run_ = 0;
};

// Phase 4: the best checkpoint on val and test, and the raw descriptors as the baseline. In a
// data-parallel job every rank evaluates its share of each (the report is rank 0's to use).
void final_report(const TrainerInputs& in, const Splits& splits, TrainingRun& run, TrainReport* report) {
  const double radius = in.data->options.radius.eval;
  const LoadedCheckpoint best = run.best_model();
  report->best_epoch = run.state().best_epoch;
  if (splits.val) report->best_score = run.best_score();
  if (splits.val) report->val = evaluate_trained(best.model, *splits.val, in);
  if (splits.test) report->test = evaluate_trained(best.model, *splits.test, in);
  const std::optional<SplitData>& final_split = splits.test ? splits.test : splits.val;
  if (final_split) {
    EvalOptions single = in.eval;
    single.seq_len = 1;
    report->raw_single_test = evaluate(nullptr, *final_split, single, radius, in.device, in.match, in.comm);
    report->raw_sequence_test = evaluate(nullptr, *final_split, in.eval, radius, in.device, in.match, in.comm);
  }
}

}  // namespace

void require_trainable(const ModelOptions& model) {
  if (is_fixed_kind(model.kind)) {
    throw UserError("model.kind: " + choice_name(model.kind) + " has no parameters to train (evaluate it with "
                    "`seqmatchnet eval CONFIG --set model.kind=" + choice_name(model.kind) + "`)");
  }
}

void require_image_model_fits(const ModelOptions& model, const Dataset& data, int64_t seq_len) {
  if (!is_image_kind(model.kind)) return;
  const SplitData train = *select_split(data, SplitName::kTrain, /*whole_if_unset=*/true, seq_len);
  make_model(model, train.reference, seq_len);
  pixels_of(train.query, model.kind);
}

TrainReport train_model(const TrainerInputs& in) {
  const Precision precision = resolve_precision(in.train.precision, in.device);
  const ProductPrecisionScope scope(precision);  // the steps, mining, validation and final evaluations
  spdlog::info("products in {}{} (train.precision {}; this CPU's bf16 instructions: {})",
               precision_description(precision, in.device),
               precision == Precision::kBf16 && is_image_kind(in.model.kind)
                   ? ", the " + choice_name(in.model.kind) + " through LibTorch's autocast (bf16 convolutions and linear layers)"
                   : "",
               choice_name(in.train.precision), cpu_bf16_features().flags());
  const Splits splits = select_splits(in);
  TrainingRun run(in, splits);  // phase 1: start or resume
  TrainReport report;
  EpochPosition position = run.resumed_position();
  for (int64_t epoch = run.first_epoch(); epoch <= in.train.epochs; ++epoch, position = EpochPosition{}) {
    if (!run.run_epoch(epoch, &position)) {
      report.interrupted = true;
      report.interrupted_at = run.interrupted_at;
      report.history = run.history();
      return report;
    }
    const EpochOutcome outcome = run.validate_and_checkpoint(epoch, position, splits.val);
    if (outcome == EpochOutcome::kPatience) {
      report.stopped_early = true;
      break;
    }
    if (outcome == EpochOutcome::kStopRequest) {
      report.interrupted = true;
      report.interrupted_at = fmt::format("the end of epoch {}", epoch);
      report.history = run.history();
      return report;
    }
  }
  report.history = run.history();
  report.precision = choice_name(precision);
  report.seconds_per_epoch = run.seconds_per_epoch();
  final_report(in, splits, run, &report);  // every rank its share; rank 0 reports
  return report;
}

std::string format_comparison_table(const TrainReport& report, const std::vector<int64_t>& wanted) {
  const RecallReport* trained = report.test ? &*report.test : report.val ? &*report.val : nullptr;
  if (!trained || !report.raw_single_test || !report.raw_sequence_test) return "";
  // Only the N that eval.recall_at computed (all three reports share it); its first three otherwise.
  std::vector<int64_t> columns;
  for (int64_t n : wanted) {
    if (std::find(trained->recall_at.begin(), trained->recall_at.end(), n) != trained->recall_at.end()) columns.push_back(n);
  }
  if (columns.empty()) columns.assign(trained->recall_at.begin(), trained->recall_at.begin() + std::min<size_t>(3, trained->recall_at.size()));
  std::ostringstream s;
  s << fmt::format("{:<32}", fmt::format("{} split, radius {}", trained->split, trained->radius));
  for (int64_t n : columns) s << fmt::format("  R@{:<4}", n);
  s << "  PR-AUC\n";
  const auto row = [&](const std::string& name, const RecallReport& r) {
    s << fmt::format("{:<32}", name);
    for (int64_t n : columns) s << fmt::format("  {:<6.3f}", r.at(n));
    s << (r.precision_recall ? fmt::format("  {:.3f}", r.precision_recall->auc) : std::string("  -")) << "\n";
  };
  row("raw, single frame (L=1)", *report.raw_single_test);
  row(fmt::format("raw, sequence matching (L={})", report.raw_sequence_test->seq_len), *report.raw_sequence_test);
  row(fmt::format("trained, sequence matching (L={})", trained->seq_len), *trained);
  return s.str();
}

}  // namespace seqmatchnet
