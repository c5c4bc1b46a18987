// Formation flight (docs/methods.md#formation): N vehicles, each its own closed loop with its own law,
// vehicle, wind and noise seed, keep slots about a formation reference by leader–follower or
// consensus coupling, with a control-barrier-function safety filter on each position loop's
// virtual control that keeps every pair at least d_min apart on the position loop's model.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "noise.hpp"
#include "projection.hpp"
#include "simulation.hpp"

namespace quadsmc {

enum class FormationStrategy { leader_follower, consensus };

inline const char* to_string(FormationStrategy s) { return s == FormationStrategy::leader_follower ? "leader_follower" : "consensus"; }

struct FormationParams {
  FormationStrategy strategy = FormationStrategy::consensus;
  std::vector<Vec3<double>> slots;            // m: each vehicle's offset from the formation reference (world frame)
  std::vector<int> leader;                    // leader–follower: each vehicle's leader, −1 for the one that tracks the reference
  std::vector<std::vector<int>> neighbours;   // consensus: undirected graph, adjacency lists
  double coupling = 1.0;                      // κ, 1/s²: consensus gain on the neighbours' formation errors (methods.md#formation-strategies)
  double coupling_damping = 1.0;              // γ, s: weight of the error rates in the consensus term
  int delay_samples = 0;                      // communication delay, in control samples
  double drop_probability = 0.0;              // each message (sender, receiver, sample) lost with this probability
  std::uint64_t seed = 0;                     // of the message losses
  bool safety_filter = true;
  double d_min = 0.3;                         // m: the separation every pair keeps
  double margin = 0.05;                       // m: the barrier keeps d_min + margin on the position loop's model (methods.md#safety-filter)
  double cbf_rate = 4.0;                      // λ, 1/s: ḧ + 2λḣ + λ²h ≥ 0 (methods.md#safety-filter)
  double accel_limit = 5.0;                   // m/s²: |u_k| per axis the filter may command (g tan 0.6 rad = 6.7 horizontally)
  double sensing_radius = 2.0;                // m: pairs farther apart are not constrained
  double sidestep_gain = 1.0;                 // 1/s: the right-hand rule that breaks symmetric deadlocks (methods.md#safety-filter)
  double tolerance = 0.05;                    // m: "in formation" when every vehicle is within this of its slot
  double metrics_from = 5.0;                  // s: formation-error statistics from this time on
};

inline Check validate(const FormationParams& f, std::size_t n) {
  Check c;
  const double inf = std::numeric_limits<double>::infinity();
  auto range = [&](const char* name, double v, double lo, double hi, const char* rule) {
    if (c && !(std::isfinite(v) && v >= lo && v <= hi)) c.fail(name, rule, v);
  };
  if (n < 1) {
    c.fail("formation.vehicles", "at least 1 vehicle", 0.0);
    return c;
  }
  if (f.slots.size() != n) c.fail("formation.slots", "one slot per vehicle", static_cast<double>(f.slots.size()));
  for (const auto& s : f.slots)
    if (c && !s.allFinite()) c.fail("formation.slots", "finite offsets (m)", inf);
  if (c && f.strategy == FormationStrategy::leader_follower) {
    if (f.leader.size() != n) c.fail("formation.leader", "one leader index per vehicle (-1: tracks the reference)", static_cast<double>(f.leader.size()));
    for (std::size_t i = 0; c && i < n; ++i) {
      int j = f.leader[i], hops = 0;
      if (j < -1 || j >= static_cast<int>(n) || j == static_cast<int>(i))
        c.fail("formation.leader", "-1 or the index of another vehicle", static_cast<double>(j));
      while (c && j >= 0 && hops <= static_cast<int>(n)) j = f.leader[static_cast<std::size_t>(j)], ++hops;
      if (c && hops > static_cast<int>(n)) c.fail("formation.leader", "a tree: following leaders ends at a vehicle with -1", static_cast<double>(i));
    }
  }
  if (c && f.strategy == FormationStrategy::consensus) {
    if (f.neighbours.size() != n) c.fail("formation.neighbours", "one adjacency list per vehicle", static_cast<double>(f.neighbours.size()));
    for (std::size_t i = 0; c && i < n; ++i)
      for (int j : f.neighbours[i]) {
        if (j < 0 || j >= static_cast<int>(n) || j == static_cast<int>(i)) {
          c.fail("formation.neighbours", "indices of other vehicles", static_cast<double>(j));
          break;
        }
        const auto& back = f.neighbours[static_cast<std::size_t>(j)];
        if (std::find(back.begin(), back.end(), static_cast<int>(i)) == back.end()) {
          c.fail("formation.neighbours", "an undirected graph (j in i's list iff i in j's)", static_cast<double>(j));
          break;
        }
      }
  }
  range("formation.coupling", f.coupling, 0.0, 1e4, "in [0, 1e4] 1/s2");
  range("formation.coupling_damping", f.coupling_damping, 0.0, 1e3, "in [0, 1e3] s");
  if (c && !(f.delay_samples >= 0 && f.delay_samples <= 10000)) c.fail("formation.delay_samples", "in [0, 10000] control samples", static_cast<double>(f.delay_samples));
  range("formation.drop_probability", f.drop_probability, 0.0, 1.0, "in [0, 1)");
  if (c && f.drop_probability >= 1.0) c.fail("formation.drop_probability", "in [0, 1)", f.drop_probability);
  range("formation.d_min", f.d_min, 0.0, 100.0, "in [0, 100] m");
  range("formation.margin", f.margin, 0.0, 100.0, "in [0, 100] m");
  range("formation.cbf_rate", f.cbf_rate, 1e-3, 1e3, "in [1e-3, 1e3] 1/s");
  range("formation.accel_limit", f.accel_limit, 0.1, 1e3, "in [0.1, 1e3] m/s2");
  range("formation.sensing_radius", f.sensing_radius, 0.0, 1e4, "in [0, 1e4] m");
  range("formation.sidestep_gain", f.sidestep_gain, 0.0, 100.0, "in [0, 100] 1/s");
  if (c && f.safety_filter && !(f.sensing_radius > f.d_min + f.margin))
    c.fail("formation.sensing_radius", "greater than d_min + margin", f.sensing_radius);
  range("formation.tolerance", f.tolerance, 1e-6, 1e3, "in [1e-6, 1e3] m");
  range("formation.metrics_from", f.metrics_from, 0.0, inf, "finite and >= 0 s");
  return c;
}

namespace formation {

/// A barrier on one vehicle's acceleration: the half-space a·u ≥ b, and `side`, the sidestep its
/// pair's right-hand rule adds to the nominal u when the nominal u violates it (zero for the box).
struct Barrier : halfspaces::Halfspace {
  Vec3<double> side = Vec3<double>::Zero();
  Barrier() = default;
  Barrier(const Vec3<double>& a_, double b_, const Vec3<double>& side_ = Vec3<double>::Zero())
      : halfspaces::Halfspace{a_, b_}, side(side_) {}
};

/// One vehicle's controller with the safety filter between its position law and the inversion:
/// the constraints are written by the swarm before each control sample.
class FilteredController {
 public:
  FilteredController() = default;
  FilteredController(const Controller<double>& c, const std::vector<Barrier>* constraints, const std::vector<Barrier>* pairs,
                     const Vec3<double>* coupling, char* infeasible, char* active)
      : ctl_(c), constraints_(constraints), pairs_(pairs), coupling_(coupling), infeasible_(infeasible), active_(active) {}
  void reset() { ctl_.reset(); }
  const VehicleFactors<double>& model_factors() const { return ctl_.model_factors(); }
  ControlStatus update(const Vec12<double>& x, const ReferenceSample<double>& ref, double Omega_r, double dt, ControlOutput<double>& out) {
    return ctl_.update(x, ref, Omega_r, dt, out, [this](Vec3<double>& u) {
      // the consensus acceleration joins the law's output (whatever the law's feedforward), then
      // the safety filter acts on the sum
      u += *coupling_;
      if (constraints_->empty()) return;
      // the nominal u with the sidestep of the right-hand rule, projected onto the barrier
      // constraints and the acceleration box; when they have no common point, the barrier
      // constraints alone (separation before the box), and the sample is counted as infeasible
      Vec3<double> nominal = u;
      for (const Barrier& c : *pairs_)
        if (c.a.dot(u) < c.b) nominal += c.side;
      Vec3<double> safe;
      bool ok = halfspaces::project(nominal, *constraints_, safe);
      *infeasible_ = !ok;
      if (!ok) ok = widened(nominal, safe);  // the box out to what the tilt limit allows
      if (!ok) relaxed(nominal, safe);
      *active_ = (safe - u).squaredNorm() > 0.0;
      u = safe;
    });
  }
  const Controller<double>& inner() const { return ctl_; }

 private:
  /// When the barrier constraints and the box have no common point, first the box widened to the
  /// horizontal acceleration the controller's tilt limit allows, g tan(max_tilt), when that is
  /// wider: separation before the margin the box keeps.
  bool widened(const Vec3<double>& nominal, Vec3<double>& safe) {
    const double wide = ctl_.model().gravity * std::tan(ctl_.config().max_tilt);
    const std::size_t boxes = constraints_->size() - pairs_->size();
    if (boxes == 0 || !(wide > -(*constraints_)[0].b)) return false;
    std::vector<Barrier>& c = work_;
    c.assign(constraints_->begin(), constraints_->end());
    for (std::size_t k = 0; k < boxes; ++k) c[k].b = -wide;
    return halfspaces::project(nominal, c, safe);
  }

  /// Then the projection onto the box and the barrier constraints each relaxed by the least
  /// common slack σ that makes them feasible (bisection on σ; at σ = max_k b_k⁺ the origin, inside
  /// the box, satisfies all).
  void relaxed(const Vec3<double>& nominal, Vec3<double>& safe) {
    std::vector<Barrier>& c = work_;
    c.assign(constraints_->begin(), constraints_->end());
    const std::size_t boxes = constraints_->size() - pairs_->size();  // the box comes first
    double hi = 0.0;
    for (std::size_t k = boxes; k < c.size(); ++k) hi = std::max(hi, c[k].b);
    hi += 1e-9 * (1.0 + hi);
    double lo = 0.0;
    auto shifted = [&](double sigma) {
      for (std::size_t k = boxes; k < c.size(); ++k) c[k].b = (*constraints_)[k].b - sigma;
    };
    for (int it = 0; it < 40 && hi - lo > 1e-6 * (1.0 + hi); ++it) {  // σ to a micro-unit
      const double mid = 0.5 * (lo + hi);
      shifted(mid);
      Vec3<double> v;
      (halfspaces::project(nominal, c, v) ? hi : lo) = mid;
    }
    shifted(hi);
    if (!halfspaces::project(nominal, c, safe)) safe = Vec3<double>::Zero();  // cannot happen: the origin is feasible at hi
  }

  Controller<double> ctl_;
  const std::vector<Barrier>* constraints_ = nullptr;  // the barrier's and the box's
  const std::vector<Barrier>* pairs_ = nullptr;        // the barrier's alone
  const Vec3<double>* coupling_ = nullptr;               // the consensus term w_i (methods.md#formation-strategies)
  std::vector<Barrier> work_;  // the relaxed copy (allocates only in an infeasible sample)
  char* infeasible_ = nullptr;  // written at each filtered update, read by the swarm
  char* active_ = nullptr;
};

}  // namespace formation

/// What a formation run reports (docs/methods.md#formation-metrics).
struct FormationResult {
  std::vector<Metrics<double>> metrics;       // each vehicle's own (tracking of its slot reference)
  std::vector<SimStatus> status;
  std::vector<double> rms_error, max_error;   // m: distance from the slot, from metrics_from on
  std::vector<double> time_in_formation;      // s: from then on within tolerance of its slot (inf: never)
  double formation_time = std::numeric_limits<double>::infinity();  // s: every vehicle within tolerance from then on
  double min_distance = std::numeric_limits<double>::infinity();    // m, over the run and every pair
  int min_pair_i = -1, min_pair_j = -1;
  double min_time = 0.0;
  long long violations = 0;                   // separations below d_min: entries of a pair into d < d_min
  long long violation_samples = 0;            // pair-samples with d < d_min
  long long filter_active_samples = 0;        // vehicle-samples where the filter changed u
  long long infeasible_samples = 0;           // vehicle-samples where no u met every constraint
  double first_infeasible_time = std::numeric_limits<double>::infinity();
  int first_infeasible_vehicle = -1;
  // logs every log_every steps: t, positions (n × 3 per sample), slot references, the minimum distance
  std::vector<double> t, positions, slot_positions, min_distance_log;
  std::vector<int> filter_active_log;         // vehicles whose u the filter changed, at the logged samples
};

/// N closed loops stepped together (docs/methods.md#formation). Each vehicle i flies `scenarios[i]` (its
/// plant, actuators, disturbance seed, wind) with `controllers[i]`, and is given, at each control
/// sample, the reference its strategy computes from the formation `reference` and the messages it
/// has received. Sizes are checked by validate(); allocation happens at set-up only.
class Swarm {
 public:
  Swarm(const std::vector<Scenario<double>>& scenarios, const std::vector<Controller<double>>& controllers,
        const Reference<double>& reference, const FormationParams& params)
      : p_(params), reference_(reference), n_(scenarios.size()) {
    // the loops hold pointers into constraints_, infeasible_ and active_: sized once, here
    constraints_.resize(n_);
    pairs_.resize(n_);
    coupling_.assign(n_, Vec3<double>::Zero());
    infeasible_.assign(n_, 0);
    active_.assign(n_, 0);
    for (auto& c : constraints_) c.reserve(n_ + 8);
    for (auto& c : pairs_) c.reserve(n_);
    loops_.reserve(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      Scenario<double> sc = scenarios[i];
      sc.reference.kind = ReferenceKind::external;
      loops_.emplace_back(sc, formation::FilteredController(controllers[i], &constraints_[i], &pairs_[i], &coupling_[i], &infeasible_[i],
                                                             &active_[i]));
    }
    history_.assign(static_cast<std::size_t>(p_.delay_samples + 1) * n_, Sent{});
    received_.assign(n_ * n_, Sent{});
    refs_.assign(n_, ReferenceSample<double>{});
    leader_of_.resize(n_);
    if (p_.strategy == FormationStrategy::leader_follower)
      for (std::size_t i = 0; i < n_; ++i)
        if (p_.leader[i] >= 0) leader_of_[i] = {p_.leader[i]};
    below_.assign(n_ * n_, 0);
  }

  /// Runs to the first scenario's duration, logging every `log_every` steps (0: no log).
  FormationResult run(long long log_every = 0) {
    FormationResult r;
    const Scenario<double>& sc0 = loops_[0].scenario();
    const long long steps = sc0.steps(), every = sc0.control_every;
    std::vector<double> sum_sq(n_, 0.0), worst(n_, 0.0), last_out(n_, 0.0);
    std::vector<long long> counted(n_, 0);
    double last_any_out = 0.0;
    bool all_ok = true;
    for (long long k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) * sc0.dt;
      const ReferenceSample<double> plan = reference_.evaluate(t);
      const bool control = k % every == 0;
      if (control) {
        communicate(k / every);
        references(plan);
        if (p_.safety_filter) constraints();
      }
      for (std::size_t i = 0; i < n_; ++i) {
        if (loops_[i].status() != SimStatus::ok) continue;
        if (control) infeasible_[i] = active_[i] = 0;
        if (!loops_[i].sample(&refs_[i])) {
          all_ok = false;
          continue;
        }
        if (control && infeasible_[i]) {
          if (r.infeasible_samples == 0) r.first_infeasible_time = t, r.first_infeasible_vehicle = static_cast<int>(i);
          ++r.infeasible_samples;
        }
        if (control && active_[i]) ++r.filter_active_samples;
      }
      // formation errors (distance from the slot about the plan) and separations at this sample
      bool any_out = false;
      for (std::size_t i = 0; i < n_; ++i) {
        const Vec3<double> e = position(i) - (plan.position + p_.slots[i]);
        const double d = e.norm();
        if (d > p_.tolerance) last_out[i] = t + sc0.dt, any_out = true;
        if (t >= p_.metrics_from - 1e-12) {
          sum_sq[i] += d * d;
          ++counted[i];
          worst[i] = std::max(worst[i], d);
        }
      }
      if (any_out) last_any_out = t + sc0.dt;
      separations(t, r);
      if (log_every > 0 && k % log_every == 0) {
        r.t.push_back(t);
        for (std::size_t i = 0; i < n_; ++i)
          for (int a = 0; a < 3; ++a) {
            r.positions.push_back(position(i)[a]);
            r.slot_positions.push_back(plan.position[a] + p_.slots[i][a]);
          }
        r.min_distance_log.push_back(sample_min_);
        r.filter_active_log.push_back(static_cast<int>(std::count(active_.begin(), active_.end(), char(1))));
      }
      if (k == steps) break;
      for (auto& l : loops_)
        if (l.status() == SimStatus::ok && !l.advance()) all_ok = false;
    }
    (void)all_ok;
    const double end = static_cast<double>(steps) * sc0.dt;
    for (std::size_t i = 0; i < n_; ++i) {
      r.metrics.push_back(loops_[i].metrics());
      r.status.push_back(loops_[i].status());
      r.rms_error.push_back(counted[i] ? std::sqrt(sum_sq[i] / static_cast<double>(counted[i])) : std::numeric_limits<double>::quiet_NaN());
      r.max_error.push_back(counted[i] ? worst[i] : std::numeric_limits<double>::quiet_NaN());
      r.time_in_formation.push_back(last_out[i] > end ? std::numeric_limits<double>::infinity() : last_out[i]);
    }
    r.formation_time = last_any_out > end ? std::numeric_limits<double>::infinity() : last_any_out;
    return r;
  }

  Swarm(const Swarm&) = delete;
  Swarm& operator=(const Swarm&) = delete;

  std::size_t size() const { return n_; }
  const ClosedLoop<double, formation::FilteredController>& loop(std::size_t i) const { return loops_[i]; }

 private:
  struct Sent {
    Vec3<double> p = Vec3<double>::Zero(), v = Vec3<double>::Zero();
    bool valid = false;
  };

  Vec3<double> position(std::size_t i) const { return loops_[i].state().segment<3>(0); }
  Vec3<double> velocity(std::size_t i) const { return loops_[i].state().segment<3>(6); }

  /// Each vehicle broadcasts its position and velocity; a receiver gets the message sent
  /// delay_samples control samples ago, unless it is lost, and then keeps the last it got.
  void communicate(long long sample) {
    const std::size_t slots = static_cast<std::size_t>(p_.delay_samples + 1);
    const std::size_t now = static_cast<std::size_t>(sample % static_cast<long long>(slots));
    for (std::size_t i = 0; i < n_; ++i) history_[now * n_ + i] = Sent{position(i), velocity(i), true};
    const long long sent_at = sample - p_.delay_samples;
    if (sent_at < 0) return;
    const std::size_t then = static_cast<std::size_t>(sent_at % static_cast<long long>(slots));
    for (std::size_t j = 0; j < n_; ++j)  // receiver, from the vehicles it listens to
      for (int sender : senders(j)) {
        const std::size_t i = static_cast<std::size_t>(sender);
        if (p_.drop_probability > 0.0) {
          const double u = uniform_open0(hash3(p_.seed, static_cast<std::uint64_t>(j * n_ + i), static_cast<std::uint64_t>(sample)));
          if (u <= p_.drop_probability) continue;
        }
        received_[j * n_ + i] = history_[then * n_ + i];
      }
  }
  /// Whom vehicle j listens to: its leader, or its neighbours.
  const std::vector<int>& senders(std::size_t j) const {
    return p_.strategy == FormationStrategy::leader_follower ? leader_of_[j] : p_.neighbours[j];
  }

  /// Each vehicle's reference (docs/methods.md#formation-strategies).
  void references(const ReferenceSample<double>& plan) {
    for (std::size_t i = 0; i < n_; ++i) {
      ReferenceSample<double> r = plan;
      r.position = plan.position + p_.slots[i];
      if (p_.strategy == FormationStrategy::leader_follower) {
        const int L = p_.leader[i];
        const Sent& m = L >= 0 ? received_[i * n_ + static_cast<std::size_t>(L)] : Sent{};
        if (L >= 0 && m.valid) {  // the slot relative to the leader's last received state
          r.position = m.p + (p_.slots[i] - p_.slots[static_cast<std::size_t>(L)]);
          r.velocity = m.v;
        }
      } else if (p_.coupling > 0.0) {
        // Ren's consensus term: −κ Σ_j [(e_i − e_j) + γ (ė_i − ė_j)], e the formation error
        const Vec3<double> e_i = position(i) - r.position, de_i = velocity(i) - plan.velocity;
        Vec3<double> w = Vec3<double>::Zero();
        for (int j : p_.neighbours[i]) {
          const Sent& m = received_[i * n_ + static_cast<std::size_t>(j)];
          if (!m.valid) continue;
          const Vec3<double> e_j = m.p - (plan.position + p_.slots[static_cast<std::size_t>(j)]), de_j = m.v - plan.velocity;
          w -= p_.coupling * ((e_i - e_j) + p_.coupling_damping * (de_i - de_j));
        }
        coupling_[i] = w;
      }
      refs_[i] = r;
    }
  }

  /// The pairwise barrier h = |p_i − p_j|² − d_min², relative degree two on the position loop's
  /// double integrator; each vehicle takes half of ḧ + 2λḣ + λ²h ≥ 0 for its deviation from the
  /// pair's common acceleration m_ij, the mean of the two vehicles' previous commands, which both
  /// know and which cancels in ḧ (docs/methods.md#safety-filter); plus the acceleration box.
  void constraints() {
    // the barrier's radius carries a margin for what the model leaves out: the acceleration is
    // realised through the attitude loop's lag, and the wind and a model error add to it
    const double lam = p_.cbf_rate, rb = p_.d_min + p_.margin, d2 = rb * rb, R2 = p_.sensing_radius * p_.sensing_radius;
    for (std::size_t i = 0; i < n_; ++i) {
      auto& c = constraints_[i];
      c.clear();
      pairs_[i].clear();
      for (int a = 0; a < 3; ++a) {
        Vec3<double> e = Vec3<double>::Zero();
        e[a] = 1.0;
        c.push_back({e, -p_.accel_limit});
        c.push_back({-e, -p_.accel_limit});
      }
    }
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = i + 1; j < n_; ++j) {
        const Vec3<double> dp = position(i) - position(j);
        const double dd = dp.squaredNorm();
        if (dd > R2) continue;
        const Vec3<double> dv = velocity(i) - velocity(j);
        const double h = dd - d2, hdot = 2.0 * dp.dot(dv);
        // ḧ = 2|Δv|² + 2Δp·(ũ_i − ũ_j) ≥ −2λḣ − λ²h with ũ = u − m_ij, half each:
        // 2Δp·u_i ≥ −(2|Δv|² + 2λḣ + λ²h)/2 + 2Δp·m_ij, and the same for j with −Δp
        const double half = -0.5 * (2.0 * dv.squaredNorm() + 2.0 * lam * hdot + lam * lam * h);
        const Vec3<double> m = 0.5 * (loops_[i].control().virtual_control + loops_[j].control().virtual_control);
        const double common = 2.0 * dp.dot(m);
        // right-hand rule: where the barrier binds, a closing pair each steps to its own right
        // (horizontally), in proportion to the closing speed, so that a head-on encounter does not
        // end in a deadlock
        const double d = std::sqrt(dd), closing = d > 0.0 ? -dp.dot(dv) / d : 0.0;
        Vec3<double> side = Vec3<double>::Zero();
        if (closing > 0.0 && d > 0.0) {
          const Vec3<double> to_j = -dp / d;  // from i towards j
          side = p_.sidestep_gain * closing * Vec3<double>(to_j[1], -to_j[0], 0.0);  // i's right, looking at j
        }
        constraints_[i].push_back({2.0 * dp, half + common, side});
        constraints_[j].push_back({-2.0 * dp, half - common, -side});  // j's right, looking at i
        pairs_[i].push_back(constraints_[i].back());
        pairs_[j].push_back(constraints_[j].back());
      }
  }

  void separations(double t, FormationResult& r) {
    double sample_min2 = std::numeric_limits<double>::infinity(), run_min2 = r.min_distance * r.min_distance;
    const double d_min2 = p_.d_min * p_.d_min;
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = i + 1; j < n_; ++j) {
        const double d2 = (position(i) - position(j)).squaredNorm();  // squared: no root for the many far pairs
        if (d2 < sample_min2) sample_min2 = d2;
        if (d2 < run_min2) run_min2 = d2, r.min_pair_i = static_cast<int>(i), r.min_pair_j = static_cast<int>(j), r.min_time = t;
        const bool below = d2 < d_min2;
        char& was = below_[i * n_ + j];
        if (below) {
          ++r.violation_samples;
          if (!was) ++r.violations;
        }
        was = below;
      }
    sample_min_ = std::sqrt(sample_min2);
    r.min_distance = std::sqrt(run_min2);
  }

  FormationParams p_;
  Reference<double> reference_;
  std::size_t n_;
  std::vector<ClosedLoop<double, formation::FilteredController>> loops_;
  std::vector<std::vector<formation::Barrier>> constraints_, pairs_;
  std::vector<Vec3<double>> coupling_;
  std::vector<char> infeasible_, active_, below_;
  std::vector<Sent> history_, received_;
  std::vector<std::vector<int>> leader_of_;
  std::vector<ReferenceSample<double>> refs_;
  double sample_min_ = std::numeric_limits<double>::infinity();
};

}  // namespace quadsmc
