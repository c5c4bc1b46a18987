// The plant's step against independent expectations (docs/design.md#step-cost):
//  * EulerTrig::shifted, the stages' sines and cosines from the first stage's, against std::sin
//    and std::cos of the shifted angles, over the whole range it is used in;
//  * plant_derivative with the vehicle's quotients made once (VehicleFactors) against the
//    equations of docs/theory.md#plant written here with their divisions;
//  * rk4_step against a textbook RK4 of that derivative, to rounding, and bit for bit where an
//    increment is too large for the shifted sines (the step then takes them directly).
#include <quadsmc/quadsmc.hpp>

#include <cmath>
#include <cstdio>

using namespace quadsmc;

namespace {
int passed = 0, failed = 0;
void check(bool ok, const char* what, double value) {
  if (ok) ++passed;
  else ++failed, std::printf("FAIL %s: %.3g\n", what, value);
}

// docs/theory.md#paper-model and theory.md#rigid-body, written the way the equations read.
Vec12<double> textbook_derivative(const Vec12<double>& x, const Vec4<double>& U, double Wr, const Vec6<double>& d,
                                  const QuadParams<double>& p, PlantModel model) {
  const double f = x[3], t = x[4], s = x[5];
  Vec12<double> dx;
  dx.segment<3>(0) = x.segment<3>(6);
  dx[6] = (std::cos(f) * std::sin(t) * std::cos(s) + std::sin(f) * std::sin(s)) * U[0] / p.mass + d[0];
  dx[7] = (std::cos(f) * std::sin(t) * std::sin(s) - std::sin(f) * std::cos(s)) * U[0] / p.mass + d[1];
  dx[8] = std::cos(f) * std::cos(t) * U[0] / p.mass - p.gravity + d[2];
  const double r1 = x[9], r2 = x[10], r3 = x[11];
  dx[9] = ((p.Iyy - p.Izz) * r2 * r3 - p.rotor_inertia * Wr * r2 + p.arm_length * U[1]) / p.Ixx + d[3];
  dx[10] = ((p.Izz - p.Ixx) * r1 * r3 + p.rotor_inertia * Wr * r1 + p.arm_length * U[2]) / p.Iyy + d[4];
  dx[11] = ((p.Ixx - p.Iyy) * r1 * r2 + U[3]) / p.Izz + d[5];
  if (model == PlantModel::paper) {
    dx.segment<3>(3) = x.segment<3>(9);
  } else {
    dx[3] = r1 + std::sin(f) * std::tan(t) * r2 + std::cos(f) * std::tan(t) * r3;
    dx[4] = std::cos(f) * r2 - std::sin(f) * r3;
    dx[5] = (std::sin(f) * r2 + std::cos(f) * r3) / std::cos(t);
  }
  return dx;
}

Vec12<double> textbook_rk4(const Vec12<double>& x, const Vec4<double>& U, double Wr, const Vec6<double>& d,
                           const QuadParams<double>& p, PlantModel m, double dt) {
  const auto F = [&](const Vec12<double>& y) { return textbook_derivative(y, U, Wr, d, p, m); };
  const Vec12<double> k1 = F(x), k2 = F(x + dt / 2 * k1), k3 = F(x + dt / 2 * k2), k4 = F(x + dt * k3);
  return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// The same RK4 from the library's own derivative, each stage taking its sines directly.
Vec12<double> direct_rk4(const Vec12<double>& x, const Vec4<double>& U, double Wr, const Vec6<double>& d,
                         const QuadParams<double>& p, PlantModel m, double dt) {
  const auto F = [&](const Vec12<double>& y) { return plant_derivative(y, U, Wr, d, p, m); };
  const Vec12<double> k1 = F(x), k2 = F(x + (dt / 2) * k1), k3 = F(x + (dt / 2) * k2), k4 = F(x + dt * k3);
  return x + (dt / 6) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

double rel(const Vec12<double>& a, const Vec12<double>& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::fmax(b.cwiseAbs().maxCoeff(), 1e-300);
}
}  // namespace

int main() {
  // 1. Shifted sines and cosines: angles over several turns, increments up to the bound 1/32.
  double worst_trig = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3<double> a(-7.0 + 14.0 * k / 19999.0, 1.3 * std::sin(0.7 * k), 40.0 * std::cos(0.11 * k));
    const double scale = (k % 7 == 0) ? 1.0 / 32.0 : std::pow(10.0, -12.0 + 10.0 * (k % 101) / 100.0);
    const Vec3<double> delta = scale * Vec3<double>(std::sin(1.3 * k), -std::cos(0.9 * k), (k & 1) ? 1.0 : -1.0);
    const EulerTrig<double> base(a[0], a[1], a[2]);
    if (!EulerTrig<double>::small_shift(delta)) continue;
    const EulerTrig<double> sh = base.shifted(delta);
    const double got[6] = {sh.sf, sh.cf, sh.st, sh.ct, sh.sp, sh.cp};
    for (int i = 0; i < 6; ++i) {  // the shifted angle summed in long double, so it is not rounded to double first
      const long double angle = static_cast<long double>(a[i / 2]) + static_cast<long double>(delta[i / 2]);
      const double want = static_cast<double>(i % 2 == 0 ? std::sin(angle) : std::cos(angle));
      worst_trig = std::fmax(worst_trig, std::fabs(got[i] - want));
    }
  }
  // sin and cos are at most 1: two ulp of 1.
  check(worst_trig <= 4.5e-16, "shifted sines and cosines, absolute error", worst_trig);
  check(!EulerTrig<double>::small_shift(Vec3<double>(0.0, 0.04, 0.0)), "an increment above 1/32 is not shifted", 0.04);

  // 2. The derivative with VehicleFactors equals the equations with their divisions.
  QuadParams<double> p;
  p.Ixx = 8.1e-3, p.Iyy = 6.9e-3, p.Izz = 1.4e-2;  // asymmetric, so every coupling term is non-zero
  const Vec6<double> d = (Vec6<double>() << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2).finished();
  const Vec4<double> U(6.8, 0.02, -0.03, 0.004);
  double worst_dx = 0;
  for (PlantModel m : {PlantModel::paper, PlantModel::rigid_body}) {
    for (int k = 0; k < 500; ++k) {
      Vec12<double> x;
      for (int i = 0; i < 12; ++i) x[i] = std::sin(0.37 * k + 1.1 * i) * (i >= 9 ? 3.0 : 1.0);
      x[4] *= 1.2;  // |θ| <= 1.2 rad, away from the rigid-body map's singularity
      worst_dx = std::fmax(worst_dx, rel(plant_derivative(x, U, 40.0, d, p, m), textbook_derivative(x, U, 40.0, d, p, m)));
    }
  }
  check(worst_dx <= 1e-14, "plant derivative against the equations, relative", worst_dx);

  // 3. RK4 steps: to rounding against the textbook RK4 with small increments; bit for bit against
  //    the library's own derivative with direct sines when an increment exceeds the bound.
  double worst_step = 0, worst_bits = 0;
  int large_steps = 0;
  for (PlantModel m : {PlantModel::paper, PlantModel::rigid_body}) {
    for (int k = 0; k < 400; ++k) {
      Vec12<double> x;
      for (int i = 0; i < 12; ++i) x[i] = std::cos(0.53 * k + 0.7 * i) * (i >= 9 ? 5.0 : 1.0);
      x[4] *= 1.2;
      const double dt = (k % 4 == 0) ? 4e-2 : 1e-4;  // up to 5 rad/s over 2e-2 s crosses the bound
      const Vec12<double> step = rk4_step(x, U, 40.0, d, p, m, dt);
      worst_step = std::fmax(worst_step, rel(step - x, textbook_rk4(x, U, 40.0, d, p, m, dt) - x));
      // every stage's increment above the bound (twice it at the first stage: the rates move within the step)
      const Vec12<double> k1 = plant_derivative(x, U, 40.0, d, p, m);
      if (dt / 2 * k1.segment<3>(3).cwiseAbs().maxCoeff() > 2.0 / 32.0) {
        ++large_steps;
        worst_bits = std::fmax(worst_bits, (step - direct_rk4(x, U, 40.0, d, p, m, dt)).cwiseAbs().maxCoeff());
      }
    }
  }
  // Relative to the increment x(t + dt) − x(t), which is what rounding acts on.
  check(worst_step <= 1e-12, "RK4 step increment against the textbook RK4, relative", worst_step);
  check(large_steps > 50 && worst_bits == 0.0, "large increments take the direct sines (bit for bit)", worst_bits);
  std::printf("trig %.3g, derivative %.3g, step %.3g (%d large); %d passed, %d failed\n", worst_trig, worst_dx, worst_step, large_steps,
              passed, failed);
  return failed ? 1 : 0;
}
