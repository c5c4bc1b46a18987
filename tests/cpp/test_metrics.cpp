// The streaming metrics of docs/methods.md#metrics, recomputed here from every logged sample of real
// runs (each law, both plants, default and moved windows), in long double.
#include <quadsmc/quadsmc.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace quadsmc;

namespace {

struct Row {
  double t;
  Vec4<double> e, U, omega;
};

int passed = 0, failed = 0;

void check(bool ok, const char* what, const char* law, double got, double want) {
  if (!ok) std::printf("FAIL %s %s: got %.17g, want %.17g\n", law, what, got, want);
  ok ? ++passed : ++failed;
}

bool close(double a, double b, double rel) {
  if (std::isinf(a) || std::isinf(b) || std::isnan(a) || std::isnan(b)) return a == b || (std::isnan(a) && std::isnan(b));
  return std::fabs(a - b) <= rel * std::fmax(std::fabs(b), 1e-300);
}

void one(LawKind kind, PlantModel plant, bool moved) {
  Scenario<double> sc;
  sc.plant = plant;
  if (moved) {
    sc.duration = 7.0;
    sc.disturbance.t_on = 4.0;
    sc.metrics.tol_position = 0.02;
    sc.metrics.tol_yaw = 0.004;
    sc.metrics.error_window_start = 0.5;
    sc.metrics.error_window_end = 6.0;
    sc.metrics.variation_window_start = 0.25;
    sc.metrics.variation_window_end = 6.5;
  }
  Controller<double> ctl(default_controller_config<double>(kind), sc.vehicle);
  std::vector<Row> rows;
  rows.reserve(static_cast<std::size_t>(sc.steps() + 1));
  const SimOutcome<double> out =
      simulate(sc, ctl, [&](const LogSample<double>& s) { rows.push_back({s.t, s.error, *s.U, *s.omega}); });
  const char* law = to_string(kind);
  check(out.status == SimStatus::ok && rows.size() == static_cast<std::size_t>(sc.steps() + 1), "run", law, double(rows.size()), 0);
  const Metrics<double>& m = out.metrics;
  const double t_on = sc.disturbance.t_on, dt = sc.dt;
  const MetricSettings<double>& w = sc.metrics;
  for (int i = 0; i < 4; ++i) {
    const double tol = i < 3 ? w.tol_position : w.tol_yaw;
    long long last_bad = -1, before = 0;
    long double sq = 0, iae = 0, itae = 0;
    long long n = 0;
    double peak_after = 0;
    long double sum_after = 0;
    long long n_after = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      const double ae = std::fabs(r.e[i]);
      if (r.t < t_on) {
        if (ae > tol) last_bad = static_cast<long long>(k);  // |e| = tol counts as settled
        ++before;
      } else {
        peak_after = std::fmax(peak_after, ae);
        sum_after += r.e[i];
        ++n_after;
      }
      if (r.t >= w.error_window_start && r.t <= w.error_window_end) {
        sq += (long double)ae * ae;
        iae += (long double)ae * dt;
        itae += (long double)ae * r.t * dt;  // weighted by time: the tuner's objective
        ++n;
      }
    }
    const double settle = last_bad < 0 ? 0.0 : last_bad == before - 1 ? INFINITY : rows[static_cast<std::size_t>(last_bad) + 1].t;
    check(close(m.settling_time[i], settle, 1e-12), "settling time", law, m.settling_time[i], settle);
    check(m.max_disturbance_error[i] == peak_after, "max error after the wind", law, m.max_disturbance_error[i], peak_after);
    const double mean_after = double(sum_after / n_after);  // signed: the steady offset
    check(std::fabs(m.mean_disturbance_error[i] - mean_after) <= 1e-10 * peak_after, "mean error after the wind", law,
          m.mean_disturbance_error[i], mean_after);
    // the library sums 1e5 doubles in order: rounding up to n·eps ≈ 2e-11 relative
    const double rmse = std::sqrt(double(sq / n));
    check(close(m.rmse[i], rmse, 1e-10), "RMSE", law, m.rmse[i], rmse);
    check(close(m.iae[i], double(iae), 1e-10), "IAE", law, m.iae[i], double(iae));
    check(close(m.itae[i], double(itae), 1e-10), "ITAE", law, m.itae[i], double(itae));
  }
  for (int i = 0; i < 4; ++i) {
    long double tv = 0;
    double peak = 0;
    bool have = false;
    double prev = 0;
    for (const Row& r : rows) {
      peak = std::fmax(peak, std::fabs(r.U[i]));
      if (r.t < w.variation_window_start || r.t > w.variation_window_end) continue;
      if (have) tv += std::fabs(r.U[i] - prev);
      prev = r.U[i];
      have = true;
    }
    check(close(m.control_variation[i], double(tv), 1e-10) || std::fabs(m.control_variation[i] - double(tv)) < 1e-15,
          "total variation", law, m.control_variation[i], double(tv));
    check(m.peak_abs_U[i] == peak, "peak |U|", law, m.peak_abs_U[i], peak);
  }
  double peak_w = 0;
  for (const Row& r : rows) peak_w = std::fmax(peak_w, r.omega.maxCoeff());
  check(m.peak_rotor_speed == peak_w, "peak rotor speed", law, m.peak_rotor_speed, peak_w);
}

}  // namespace

int main() {
  for (LawKind kind : {LawKind::gftsmc, LawKind::ntsmc, LawKind::smc, LawKind::pid})
    for (PlantModel plant : {PlantModel::paper, PlantModel::rigid_body})
      for (bool moved : {false, true}) one(kind, plant, moved);
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
