// The error-state (multiplicative) extended Kalman filter of docs/theory.md#kalman-filter: the IMU is the
// process input, the position source (motion capture or GNSS) the measurement; the state is
// position, velocity, attitude, gyro bias and accelerometer bias. A delayed measurement is fused
// at the instant it was taken: the filter runs on a delayed time horizon, latency IMU periods
// behind the present, and the present estimate is predicted from it through the buffered IMU
// samples (docs/theory.md#kalman-filter, "delayed measurements").
//
// Written in the lanes vocabulary (lanes.hpp): one vehicle (float or double) and a pack of
// vehicles (the batch engine) run these formulas. No allocation; plain data.
#pragma once

#include "rotation.hpp"
#include "sensing.hpp"

namespace quadsmc {

/// Why the estimator stopped trusting itself (the run then stops with this reason).
enum class EstimatorHealth { ok, not_finite, refused };

template <class T> class ErrorStateKalmanFilter {
 public:
  static constexpr int n = 15;  // δp, δv, δθ, δb_g, δb_a
  using Mat = Eigen::Matrix<T, n, n>;
  using M = lanes::Mask<T>;

  ErrorStateKalmanFilter() = default;

  /// Starts at the true initial pose and velocity with zero bias estimates; the covariance holds
  /// the stack's initial σ and the IMU's turn-on bias σ (docs/theory.md#kalman-filter).
  void reset(const EstimatorParams<T>& e, const ImuParams<T>& imu, const PositionSensorParams<T>& ps, T imu_period, int latency_ticks,
             const Vec3<T>& p0, const Vec3<T>& v0, const Vec4<T>& q0, T gravity, T max_refused_updates) {
    h_ = imu_period;
    latency_ = latency_ticks;
    gravity_ = gravity;
    gate_ = e.gate;
    max_refused_ = max_refused_updates;
    ps_ = ps;
    sigma_g2_ = imu.gyro_noise_density * imu.gyro_noise_density * h_;
    sigma_a2_ = imu.accel_noise_density * imu.accel_noise_density * h_;
    walk_g2_ = imu.gyro_bias_random_walk * imu.gyro_bias_random_walk * h_;
    walk_a2_ = imu.accel_bias_random_walk * imu.accel_bias_random_walk * h_;
    p_ = p0, v_ = v0, q_ = q0;
    bg_.setZero(), ba_.setZero();
    P_.setZero();
    const T d[5] = {e.initial_position_sigma, e.initial_velocity_sigma, e.initial_attitude_sigma, imu.gyro_turn_on_bias,
                    imu.accel_turn_on_bias};
    for (int b = 0; b < 5; ++b)
      for (int i = 0; i < 3; ++i) P_(3 * b + i, 3 * b + i) = lanes::max(d[b] * d[b], T(1e-18));
    horizon_ = 0;
    newest_ = 0;
    refused_ = T(0);
    health_ = M(false);
    refused_out_ = M(false);
    last_nis_ = T(0);
    last_gyro_.setZero();
  }

  /// IMU sample `tick` (≥ 1): stored; the horizon moves to tick − latency, fusing nothing.
  void push(long long tick, const ImuSample<T>& s) {
    buffer_[tick % kCapacity] = s;
    newest_ = tick;
    last_gyro_ = s.gyro;
    while (horizon_ < tick - latency_) {
      ++horizon_;
      propagate(buffer_[horizon_ % kCapacity]);
    }
  }

  /// Fuses a position-source sample taken at the horizon's tick (docs/theory.md#kalman-filter). A sample
  /// whose NIS exceeds the gate is refused; `active` leaves lanes out (stopped runs).
  void fuse(const PositionSample<T>& m, M active = M(true)) {
    refused_out_ = M(false);
    update_block(0, m.position - p_, ps_.position_noise, active);
    if (ps_.kind == PositionSource::gnss) update_block(3, m.velocity - v_, ps_.velocity_noise, active);
    if (ps_.kind == PositionSource::motion_capture && ps_.attitude)
      update_block(6, rot::log(rot::multiply(rot::conjugate(q_), m.attitude)), ps_.attitude_noise, active);
    refused_ = lanes::select<T>(active && refused_out_, refused_ + T(1), lanes::select<T>(active, T(0), refused_));
    health_ = health_ || (refused_ > max_refused_);
  }

  /// The present estimate (tick `newest`): the horizon's nominal state predicted through the
  /// buffered samples. Body rate: the newest gyro sample less the bias estimate.
  void present(Vec3<T>& p, Vec3<T>& v, Vec4<T>& q, Vec3<T>& body_rate) const {
    Vec3<T> pp = p_, vv = v_;
    Vec4<T> qq = q_;
    for (long long t = horizon_ + 1; t <= newest_; ++t) predict_nominal(buffer_[t % kCapacity], pp, vv, qq);
    p = pp, v = vv, q = qq;
    body_rate = last_gyro_ - bg_;
  }

  /// Per lane: the covariance is finite (it is checked after each fusion and step).
  M covariance_finite() const {
    M ok = M(true);
    for (int i = 0; i < n; ++i) ok = ok && lanes::isfinite(P_(i, i)) && P_(i, i) >= T(0);
    return ok;
  }
  /// Per lane: refused for longer than allowed.
  M refused_too_long() const { return health_; }

  /// Normalised estimation error squared at the horizon against the true error state
  /// (δp, δv, δθ, δb_g, δb_a), for consistency checks (docs/theory.md#kalman-filter).
  T nees(const Vec3<T>& p, const Vec3<T>& v, const Vec4<T>& q, const Vec3<T>& bg, const Vec3<T>& ba) const {
    static_assert(lanes::width<T> == 1, "nees() is for one vehicle");
    Eigen::Matrix<T, n, 1> e;
    e.template segment<3>(0) = p - p_;
    e.template segment<3>(3) = v - v_;
    e.template segment<3>(6) = rot::log(rot::multiply(rot::conjugate(q_), q));
    e.template segment<3>(9) = bg - bg_;
    e.template segment<3>(12) = ba - ba_;
    // eᵀ P⁻¹ e by a Cholesky factorisation P = L Lᵀ: |L⁻¹ e|²
    Mat L = Mat::Zero();
    for (int j = 0; j < n; ++j) {
      T d = P_(j, j);
      for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
      if (!(d > T(0))) return std::numeric_limits<T>::quiet_NaN();
      L(j, j) = std::sqrt(d);
      for (int i = j + 1; i < n; ++i) {
        T s = P_(i, j);
        for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
        L(i, j) = s / L(j, j);
      }
    }
    T sum = T(0);
    Eigen::Matrix<T, n, 1> y;
    for (int i = 0; i < n; ++i) {
      T s = e[i];
      for (int k = 0; k < i; ++k) s -= L(i, k) * y[k];
      y[i] = s / L(i, i);
      sum += y[i] * y[i];
    }
    return sum;
  }

  long long horizon() const { return horizon_; }
  long long newest() const { return newest_; }
  int latency() const { return latency_; }
  T last_nis() const { return last_nis_; }  // of the position block of the newest fusion
  T gate() const { return gate_; }
  M refused_last() const { return refused_out_; }  // per lane: the newest fusion refused a block
  const Mat& covariance() const { return P_; }
  const Vec3<T>& position() const { return p_; }  // at the horizon
  const Vec3<T>& velocity() const { return v_; }
  const Vec4<T>& attitude() const { return q_; }
  const Vec3<T>& gyro_bias() const { return bg_; }
  const Vec3<T>& accel_bias() const { return ba_; }

  static constexpr int kCapacity = kMaxLatencyTicks + 1;

 private:
  /// The nominal state over one IMU period (docs/theory.md#kalman-filter, eq. "propagation").
  void predict_nominal(const ImuSample<T>& s, Vec3<T>& p, Vec3<T>& v, Vec4<T>& q) const {
    const Vec3<T> w = s.gyro - bg_, f = s.accel - ba_;
    const rot::Mat3<T> R = rot::matrix(q);
    Vec3<T> a = R * f;
    a[2] -= gravity_;
    p += h_ * v + (T(0.5) * h_ * h_) * a;
    v += h_ * a;
    q = rot::normalized(rot::multiply(q, rot::exp(Vec3<T>(h_ * w))));
  }

  /// Nominal step and the error covariance P ← F P Fᵀ + Q with F of docs/theory.md#kalman-filter,
  /// applied by blocks (F is sparse: identity but for five 3×3 blocks).
  void propagate(const ImuSample<T>& s) {
    const Vec3<T> w = s.gyro - bg_, f = s.accel - ba_;
    const rot::Mat3<T> R = rot::matrix(q_);
    // the blocks of F before the nominal state moves
    const rot::Mat3<T> A = -h_ * (R * rot::skew(f));               // ∂δv/∂δθ
    const rot::Mat3<T> B = -h_ * R;                                 // ∂δv/∂δb_a
    const rot::Mat3<T> G = rot::matrix(rot::exp(Vec3<T>(-h_ * w)));  // ∂δθ/∂δθ = R(ω h)ᵀ
    predict_nominal(s, p_, v_, q_);
    apply_rows(P_, A, B, G);  // F P
    apply_cols(P_, A, B, G);  // (F P) Fᵀ, in place: no copy of the 15 × 15 matrix
    for (int i = 0; i < 3; ++i) {
      P_(3 + i, 3 + i) += sigma_a2_;
      P_(6 + i, 6 + i) += sigma_g2_;
      P_(9 + i, 9 + i) += walk_g2_;
      P_(12 + i, 12 + i) += walk_a2_;
    }
  }

  /// X ← F X for the F of propagate(): rows of δp, δv and δθ change.
  void apply_rows(Mat& X, const rot::Mat3<T>& A, const rot::Mat3<T>& B, const rot::Mat3<T>& G) const {
    for (int c = 0; c < n; ++c) {
      const Vec3<T> xv(X(3, c), X(4, c), X(5, c)), xt(X(6, c), X(7, c), X(8, c)), xg(X(9, c), X(10, c), X(11, c)),
          xa(X(12, c), X(13, c), X(14, c));
      const Vec3<T> dv = A * xt + B * xa, dt = G * xt - h_ * xg;
      for (int i = 0; i < 3; ++i) {
        X(i, c) += h_ * xv[i];
        X(3 + i, c) += dv[i];
        X(6 + i, c) = dt[i];
      }
    }
  }

  /// X ← X Fᵀ: the same transformation on each row's entries (columns of δp, δv and δθ).
  void apply_cols(Mat& X, const rot::Mat3<T>& A, const rot::Mat3<T>& B, const rot::Mat3<T>& G) const {
    for (int r = 0; r < n; ++r) {
      const Vec3<T> xv(X(r, 3), X(r, 4), X(r, 5)), xt(X(r, 6), X(r, 7), X(r, 8)), xg(X(r, 9), X(r, 10), X(r, 11)),
          xa(X(r, 12), X(r, 13), X(r, 14));
      const Vec3<T> dv = A * xt + B * xa, dt = G * xt - h_ * xg;
      for (int i = 0; i < 3; ++i) {
        X(r, i) += h_ * xv[i];
        X(r, 3 + i) += dv[i];
        X(r, 6 + i) = dt[i];
      }
    }
  }

  /// Fuses a measurement of the 3-block at `b` (0: position, 3: velocity, 6: attitude) with
  /// residual r and noise σ per axis: S = P_bb + σ² I, K = P_·b S⁻¹, the reset of the attitude
  /// error after injection (docs/theory.md#kalman-filter).
  void update_block(int b, const Vec3<T>& r, T sigma, M active) {
    rot::Mat3<T> S = P_.template block<3, 3>(b, b);
    for (int i = 0; i < 3; ++i) S(i, i) += sigma * sigma;
    const rot::Mat3<T> Si = inverse(S);
    const Vec3<T> Sir = Si * r;
    const T nis = r.dot(Sir);
    if (b == 0) last_nis_ = nis;
    const M refuse = !(nis <= gate_);
    refused_out_ = refused_out_ || refuse;
    const M take = active && !refuse;
    if (!lanes::any(take)) return;
    // K = P Hᵀ S⁻¹ and P ← P − K (H P), by hand: the same order of operations for one vehicle
    // and for a pack (Eigen's general products do not take packs)
    Eigen::Matrix<T, n, 3> K;
    Eigen::Matrix<T, n, 1> dx;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 3; ++j) K(i, j) = P_(i, b) * Si(0, j) + P_(i, b + 1) * Si(1, j) + P_(i, b + 2) * Si(2, j);
      dx[i] = K(i, 0) * r[0] + K(i, 1) * r[1] + K(i, 2) * r[2];
    }
    Mat Pn;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        const T a = P_(i, j) - (K(i, 0) * P_(j, b) + K(i, 1) * P_(j, b + 1) + K(i, 2) * P_(j, b + 2));
        const T c = P_(j, i) - (K(j, 0) * P_(i, b) + K(j, 1) * P_(i, b + 1) + K(j, 2) * P_(i, b + 2));
        Pn(i, j) = Pn(j, i) = T(0.5) * (a + c);
      }
    // injection: the nominal state absorbs the error estimate, then the error resets to zero with
    // G = I − ½[δθ]× on the attitude block (P ← G P Gᵀ)
    const Vec3<T> dth = dx.template segment<3>(6);
    const rot::Mat3<T> Gr = rot::Mat3<T>::Identity() - T(0.5) * rot::skew(dth);
    for (int c = 0; c < n; ++c) {
      const Vec3<T> col = Gr * Vec3<T>(Pn(6, c), Pn(7, c), Pn(8, c));
      for (int i = 0; i < 3; ++i) Pn(6 + i, c) = col[i];
    }
    for (int rr = 0; rr < n; ++rr) {
      const Vec3<T> row = Gr * Vec3<T>(Pn(rr, 6), Pn(rr, 7), Pn(rr, 8));
      for (int i = 0; i < 3; ++i) Pn(rr, 6 + i) = row[i];
    }
    const Vec4<T> qn = rot::normalized(rot::multiply(q_, rot::exp(dth)));
    for (int i = 0; i < 3; ++i) {
      p_[i] = lanes::select<T>(take, p_[i] + dx[i], p_[i]);
      v_[i] = lanes::select<T>(take, v_[i] + dx[3 + i], v_[i]);
      bg_[i] = lanes::select<T>(take, bg_[i] + dx[9 + i], bg_[i]);
      ba_[i] = lanes::select<T>(take, ba_[i] + dx[12 + i], ba_[i]);
    }
    for (int i = 0; i < 4; ++i) q_[i] = lanes::select<T>(take, qn[i], q_[i]);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P_(i, j) = lanes::select<T>(take, Pn(i, j), P_(i, j));
  }

  /// The inverse of a symmetric positive definite 3×3 matrix by cofactors.
  static rot::Mat3<T> inverse(const rot::Mat3<T>& S) {
    rot::Mat3<T> C;
    C(0, 0) = S(1, 1) * S(2, 2) - S(1, 2) * S(2, 1);
    C(0, 1) = S(0, 2) * S(2, 1) - S(0, 1) * S(2, 2);
    C(0, 2) = S(0, 1) * S(1, 2) - S(0, 2) * S(1, 1);
    C(1, 0) = S(1, 2) * S(2, 0) - S(1, 0) * S(2, 2);
    C(1, 1) = S(0, 0) * S(2, 2) - S(0, 2) * S(2, 0);
    C(1, 2) = S(0, 2) * S(1, 0) - S(0, 0) * S(1, 2);
    C(2, 0) = S(1, 0) * S(2, 1) - S(1, 1) * S(2, 0);
    C(2, 1) = S(0, 1) * S(2, 0) - S(0, 0) * S(2, 1);
    C(2, 2) = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    const T det = S(0, 0) * C(0, 0) + S(0, 1) * C(1, 0) + S(0, 2) * C(2, 0);
    return C * (T(1) / det);
  }

  T h_ = T(1e-3), gravity_ = T(9.81), gate_ = T(16.27), max_refused_ = T(100);
  int latency_ = 0;
  PositionSensorParams<T> ps_;
  T sigma_g2_ = T(0), sigma_a2_ = T(0), walk_g2_ = T(0), walk_a2_ = T(0);
  Vec3<T> p_ = Vec3<T>::Zero(), v_ = Vec3<T>::Zero(), bg_ = Vec3<T>::Zero(), ba_ = Vec3<T>::Zero();
  Vec4<T> q_ = Vec4<T>(T(1), T(0), T(0), T(0));
  Mat P_ = Mat::Identity();
  long long horizon_ = 0, newest_ = 0;
  T refused_ = T(0), last_nis_ = T(0);
  M health_ = M(false), refused_out_ = M(false);
  Vec3<T> last_gyro_ = Vec3<T>::Zero();
  ImuSample<T> buffer_[kCapacity];
};

}  // namespace quadsmc
