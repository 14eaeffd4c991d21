#pragma once
// CMA-ES (internal to hmpc tune; tests/unit/eval/test_tune.cpp).
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

namespace hmpc::detail {

/// The standard CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial",
/// 2016: default population lambda = 4 + floor(3 ln d), log weights over the
/// best mu = lambda / 2, cumulative step-size adaptation, rank-one and
/// rank-mu covariance updates) minimising f over R^d, d >= 1. Meant for the
/// unit cube of normalised settings: sigma is capped at 1, the cube's side;
/// keeping the points inside is the caller's (tune evaluates a point's
/// projection and ranks it with a penalty on the distance). Deterministic
/// for a seed (std::mt19937_64 and std::normal_distribution of the build's
/// standard library).
class CmaEs {
 public:
  CmaEs(const Eigen::VectorXd& mean, double sigma, std::uint64_t seed)
      : d_(static_cast<int>(mean.size())), m_(mean), sigma_(sigma), rng_(seed) {
    lambda_ = 4 + static_cast<int>(std::floor(3.0 * std::log(d_)));
    mu_ = lambda_ / 2;
    w_.resize(mu_);
    for (int i = 0; i < mu_; ++i) w_[i] = std::log((lambda_ + 1) / 2.0) - std::log(i + 1.0);
    w_ /= w_.sum();
    mueff_ = 1.0 / w_.squaredNorm();
    cc_ = (4.0 + mueff_ / d_) / (d_ + 4.0 + 2.0 * mueff_ / d_);
    cs_ = (mueff_ + 2.0) / (d_ + mueff_ + 5.0);
    c1_ = 2.0 / ((d_ + 1.3) * (d_ + 1.3) + mueff_);
    cmu_ = std::min(1.0 - c1_,
                    2.0 * (mueff_ - 2.0 + 1.0 / mueff_) / ((d_ + 2.0) * (d_ + 2.0) + mueff_));
    damps_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff_ - 1.0) / (d_ + 1.0)) - 1.0) + cs_;
    chin_ = std::sqrt(d_) * (1.0 - 1.0 / (4.0 * d_) + 1.0 / (21.0 * d_ * d_));
    pc_ = Eigen::VectorXd::Zero(d_);
    ps_ = Eigen::VectorXd::Zero(d_);
    C_ = Eigen::MatrixXd::Identity(d_, d_);
    B_ = C_;
    D_ = Eigen::VectorXd::Ones(d_);
  }

  int lambda() const { return lambda_; }
  const Eigen::VectorXd& mean() const { return m_; }
  double sigma() const { return sigma_; }

  /// lambda new points (unclamped), drawn from N(m, sigma^2 C).
  std::vector<Eigen::VectorXd> ask() {
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<Eigen::VectorXd> x(lambda_);
    for (auto& xi : x) {
      Eigen::VectorXd z(d_);
      for (int j = 0; j < d_; ++j) z[j] = normal(rng_);
      xi = m_ + sigma_ * (B_ * D_.cwiseProduct(z));
    }
    return x;
  }

  /// Update from the points of the last ask() (all lambda) and their costs.
  void tell(const std::vector<Eigen::VectorXd>& x, const std::vector<double>& f) {
    std::vector<int> order(x.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
    const Eigen::VectorXd old = m_;
    m_.setZero();
    for (int i = 0; i < mu_; ++i) m_ += w_[i] * x[order[i]];
    const Eigen::VectorXd yw = (m_ - old) / sigma_;
    const Eigen::VectorXd Cinvsqrt_yw = B_ * (B_.transpose() * yw).cwiseQuotient(D_);
    ps_ = (1.0 - cs_) * ps_ + std::sqrt(cs_ * (2.0 - cs_) * mueff_) * Cinvsqrt_yw;
    ++gen_;
    const double psn = ps_.norm() / std::sqrt(1.0 - std::pow(1.0 - cs_, 2.0 * gen_));
    const bool hs = psn < (1.4 + 2.0 / (d_ + 1.0)) * chin_;
    pc_ = (1.0 - cc_) * pc_ + (hs ? std::sqrt(cc_ * (2.0 - cc_) * mueff_) : 0.0) * yw;
    Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(d_, d_);
    for (int i = 0; i < mu_; ++i) {
      const Eigen::VectorXd y = (x[order[i]] - old) / sigma_;
      rank_mu += w_[i] * y * y.transpose();
    }
    C_ = (1.0 - c1_ - cmu_) * C_ +
         c1_ * (pc_ * pc_.transpose() + (hs ? 0.0 : cc_ * (2.0 - cc_)) * C_) + cmu_ * rank_mu;
    sigma_ *= std::exp((cs_ / damps_) * (ps_.norm() / chin_ - 1.0));
    sigma_ = std::min(sigma_, 1.0);  // the cube's side: no further spread is meaningful
    C_ = 0.5 * (C_ + C_.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C_);
    B_ = eig.eigenvectors();
    D_ = eig.eigenvalues().cwiseMax(1e-20).cwiseSqrt();
  }

 private:
  int d_, lambda_ = 0, mu_ = 0, gen_ = 0;
  Eigen::VectorXd m_, w_, pc_, ps_, D_;
  Eigen::MatrixXd C_, B_;
  double sigma_, mueff_ = 0, cc_ = 0, cs_ = 0, c1_ = 0, cmu_ = 0, damps_ = 0, chin_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace hmpc::detail
