#pragma once
// The mechanism shared by the online estimators of this folder (miss rate,
// false-candidate rate, pixel noise): a weighted mean over observations
// whose weights decay by `forgetting` per observation (an exponential
// window of about 1 / (1 - forgetting) observations), shrunk towards a
// prior worth `prior_weight` observations:
//
//   mean = (prior_weight * prior + sum_j f^(n-j) value_j)
//          / (prior_weight + sum_j f^(n-j) weight_j)
//
// `value` is an observation's contribution to the numerator (its weight
// times what it measures), so a count per frame, a hit/miss and a squared
// residual with its degrees of freedom are all one Add.
namespace skywatch {

class DiscountedMean {
 public:
  void Add(double value, double weight, double forgetting) {
    sum_ = forgetting * sum_ + value;
    weight_ = forgetting * weight_ + weight;
  }
  // No weight observed yet (the estimators then answer the prior itself,
  // unclamped).
  bool empty() const { return !(weight_ > 0); }
  double Mean(double prior, double prior_weight) const {
    return (prior_weight * prior + sum_) / (prior_weight + weight_);
  }
  double weight() const { return weight_; }

 private:
  double sum_ = 0.0, weight_ = 0.0;
};

}  // namespace skywatch
