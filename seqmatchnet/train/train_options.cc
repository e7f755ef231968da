#include "seqmatchnet/train/train_options.h"

#include "seqmatchnet/match/velocity.h"

#include <cmath>

namespace seqmatchnet {

namespace {
std::string str(double v) { return std::to_string(v); }
std::string str(int64_t v) { return std::to_string(v); }
}  // namespace

void TrainOptions::check(const std::string& p) const {
  require(seq_len >= 1, p, "seq_len", "a sequence length >= 1, got " + str(seq_len));
  check_velocities(velocities, p, "velocities");
  require(margin > 0, p, "margin", "a positive number, got " + str(margin));
  require(epochs >= 1, p, "epochs", "an integer >= 1, got " + str(epochs));
  require(batch_size >= 1, p, "batch_size", "an integer >= 1, got " + str(batch_size));
  require(negatives >= 1, p, "negatives", "an integer >= 1, got " + str(negatives));
  require(negative_pool >= 1, p, "negative_pool", "an integer >= 1, got " + str(negative_pool));
  require(hard_candidates >= negatives, p, "hard_candidates", "an integer >= train.negatives, got " + str(hard_candidates));
  require(cache_refresh >= 1, p, "cache_refresh", "an integer >= 1, got " + str(cache_refresh));
  require(lr > 0, p, "lr", "a positive learning rate, got " + str(lr));
  require(momentum >= 0 && momentum < 1, p, "momentum", "a number in [0, 1), got " + str(momentum));
  require(weight_decay >= 0, p, "weight_decay", "a number >= 0, got " + str(weight_decay));
  require(lr_step >= 1, p, "lr_step", "an integer >= 1, got " + str(lr_step));
  require(lr_gamma > 0 && lr_gamma <= 1, p, "lr_gamma", "a number in (0, 1], got " + str(lr_gamma));
  require(patience >= 0, p, "patience", "an integer >= 0 (0 = no early stopping), got " + str(patience));
  require(frames_per_pass >= 1, p, "frames_per_pass", "an integer >= 1, got " + str(frames_per_pass));
  augment.check(config_key(p, "augment"));
}

void AugmentOptions::check(const std::string& p) const {
  require(brightness >= 0 && brightness <= 1, p, "brightness", "a share of the 0..255 range in [0, 1], got " + str(brightness));
  require(contrast >= 0 && contrast < 1, p, "contrast", "a number in [0, 1), got " + str(contrast));
  require(shift >= 0, p, "shift", "a number of pixels >= 0, got " + str(shift));
}

double TrainOptions::hinge_margin() const { return std::sqrt(margin); }

}  // namespace seqmatchnet
