// The replay in double precision with the C++ headers (the reference the float builds are
// compared with): the same inputs, the same conversion (flight_adapter.hpp), the same defaults.
#include <quadsmc/controller.hpp>
#include <quadsmc/defaults.hpp>
#include <quadsmc/flight_adapter.hpp>

#include <cstdio>

#include "inputs.h"

int main() {
  using namespace quadsmc;
  const LawKind kinds[9] = {LawKind::gftsmc, LawKind::ntsmc, LawKind::smc, LawKind::pid, LawKind::stsmc, LawKind::mellinger, LawKind::se3,
                           LawKind::indi, LawKind::l1};
  int failed = 0;
  for (const LawKind kind : kinds) {
    Controller<double> ctl(default_controller_config<double>(kind), QuadParams<double>());
    for (int i = 0; i < QUADSMC_INPUT_ROWS; ++i) {
      const float* in = quadsmc_inputs[i];
      FlightState<double> fs;
      fs.position = Vec3<double>(in[0], in[1], in[2]);
      fs.velocity = Vec3<double>(in[3], in[4], in[5]);
      fs.quaternion = Vec4<double>(in[6], in[7], in[8], in[9]);
      fs.body_rates = Vec3<double>(in[10], in[11], in[12]);
      ReferenceSample<double> r;
      r.position = Vec3<double>(in[13], in[14], in[15]);
      r.velocity = Vec3<double>(in[16], in[17], in[18]);
      r.acceleration = Vec3<double>(in[19], in[20], in[21]);
      r.yaw = in[22];
      r.yaw_rate = in[23];
      r.yaw_acceleration = in[24];
      Vec12<double> x;
      ControlOutput<double> out;
      if (to_controller_state(fs, x, 1.5) != AdapterStatus::ok ||
          ctl.update(x, r, double(in[25]), double(QUADSMC_INPUT_DT), out) != ControlStatus::ok) {
        ++failed;
        continue;
      }
      std::printf("U %s %d %.17g %.17g %.17g %.17g\n", to_string(kind), i, out.U[0], out.U[1], out.U[2], out.U[3]);
    }
  }
  std::printf("DONE %s\n", failed == 0 ? "ok" : "failed");
  return failed == 0 ? 0 : 1;
}
