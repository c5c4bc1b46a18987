// Default controllers (SPEC §10 default_controller): sound gains that track the paper spiral on
// both plant models. They are the one place these numbers live; Python and the FMUs read them.
#pragma once

#include "controller.hpp"

namespace quadsmc {

template <class T> ChannelLaw<T> default_position_law(LawKind kind) {
  ChannelLaw<T> law;
  law.kind = kind;
  // Position loop: error dynamics ë = v + d with |d| ≲ 1.6 m/s² under the paper's wind.
  law.gftsmc.alpha.setConstant(T(2)); law.gftsmc.beta.setConstant(T(2));
  law.gftsmc.gamma1.setConstant(T(1.4)); law.gftsmc.gamma2.setConstant(T(0.6));
  law.gftsmc.k1.setConstant(T(4)); law.gftsmc.k2.setConstant(T(4));
  law.gftsmc.rho1.setConstant(T(1.4)); law.gftsmc.rho2.setConstant(T(0.6));
  law.gftsmc.eta.setConstant(T(2)); law.gftsmc.phi.setConstant(T(0.1)); law.gftsmc.eps.setConstant(T(0.01));
  law.ntsmc.beta.setConstant(T(2)); law.ntsmc.p.setConstant(T(5)); law.ntsmc.q.setConstant(T(3));
  law.ntsmc.k.setConstant(T(4)); law.ntsmc.eta.setConstant(T(2)); law.ntsmc.phi.setConstant(T(0.1));
  law.smc.c.setConstant(T(2)); law.smc.k.setConstant(T(4)); law.smc.eta.setConstant(T(2)); law.smc.phi.setConstant(T(0.1));
  law.pid.kp.setConstant(T(6)); law.pid.ki.setConstant(T(2)); law.pid.kd.setConstant(T(4)); law.pid.i_max.setConstant(T(2));
  return law;
}

template <class T> ChannelLaw<T> default_attitude_law(LawKind kind) {
  ChannelLaw<T> law;
  law.kind = kind;
  // Attitude loop: roll and pitch several times faster than the position loop (time-scale
  // separation); yaw softer, since a quadrotor's yaw authority (drag torque) is small.
  const auto rpy = [](T roll_pitch, T yaw) { return Vec3<T>(roll_pitch, roll_pitch, yaw); };
  law.gftsmc.alpha = rpy(T(8), T(3)); law.gftsmc.beta = rpy(T(8), T(3));
  law.gftsmc.gamma1.setConstant(T(1.4)); law.gftsmc.gamma2.setConstant(T(0.6));
  law.gftsmc.k1 = rpy(T(10), T(2)); law.gftsmc.k2 = rpy(T(20), T(4));
  law.gftsmc.rho1.setConstant(T(1.4)); law.gftsmc.rho2.setConstant(T(0.6));
  law.gftsmc.eta = rpy(T(2), T(1)); law.gftsmc.phi.setConstant(T(0.1)); law.gftsmc.eps.setConstant(T(0.01));
  law.ntsmc.beta = rpy(T(8), T(3)); law.ntsmc.p.setConstant(T(5)); law.ntsmc.q.setConstant(T(3));
  law.ntsmc.k = rpy(T(20), T(5)); law.ntsmc.eta = rpy(T(2), T(1)); law.ntsmc.phi.setConstant(T(0.1));
  law.smc.c = rpy(T(8), T(3)); law.smc.k = rpy(T(20), T(5)); law.smc.eta = rpy(T(2), T(1)); law.smc.phi.setConstant(T(0.1));
  law.pid.kp = rpy(T(150), T(20)); law.pid.ki = rpy(T(10), T(2)); law.pid.kd = rpy(T(25), T(8)); law.pid.i_max.setConstant(T(0.5));
  return law;
}

/// Both loops of one kind, with the default inversion and command filter settings.
template <class T> ControllerConfig<T> default_controller_config(LawKind kind) {
  ControllerConfig<T> c;
  c.position = default_position_law<T>(kind);
  c.attitude = default_attitude_law<T>(kind);
  return c;
}

}  // namespace quadsmc
