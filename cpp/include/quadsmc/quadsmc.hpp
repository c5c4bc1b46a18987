// Umbrella header of quadsmc: quadrotor trajectory tracking with sliding-mode controllers.
#pragma once

#include "actuators.hpp"
#include "controller.hpp"
#include "defaults.hpp"
#include "disturbance.hpp"
#include "estimator.hpp"
#include "laws.hpp"
#include "metrics.hpp"
#include "mixing.hpp"
#include "noise.hpp"
#include "params.hpp"
#include "plant.hpp"
#include "reference.hpp"
#include "rotation.hpp"
#include "sensing.hpp"
#include "simulation.hpp"
#include "types.hpp"
#include "vehicles.hpp"
#include "wind.hpp"

namespace quadsmc {
constexpr const char* version = "0.1.0";
}
