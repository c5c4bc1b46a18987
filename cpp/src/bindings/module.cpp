// pybind11 module quadsmc._core: exposes the C++ library to Python, one file per subsystem
// (vehicle.cpp, laws.cpp, controller.cpp, stack.cpp, scenario.cpp, engines.cpp, wind.cpp, formation.cpp; shared conversions in
// common.hpp). No control law or model is written in these files: they convert between Python
// objects and the library's structs.
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "quadsmc C++ core: dynamics, sliding-mode laws and RK4 simulation (see quadsmc for the API).";
  m.attr("__version__") = quadsmc::version;

  quadsmc_py::bind_vehicle(m);
  quadsmc_py::bind_laws(m);
  quadsmc_py::bind_controller(m);
  quadsmc_py::bind_stack(m);
  quadsmc_py::bind_scenario(m);
  quadsmc_py::bind_runs(m);
  quadsmc_py::bind_wind(m);
  quadsmc_py::bind_formation(m);
}
