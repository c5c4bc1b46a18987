// Bindings of formation flight (docs/methods.md#formation): the swarm of quadsmc/formation.hpp, driven from
// quadsmc.formation (python/quadsmc/formation.py), which builds the slots, graphs and vehicles.
#include <quadsmc/formation.hpp>
#include <quadsmc/projection.hpp>

#include "common.hpp"

namespace quadsmc_py {

namespace {

FormationParams params_from(const py::dict& o, std::size_t n) {
  FormationParams f;
  const std::string strategy = o["strategy"].cast<std::string>();
  if (strategy == "leader_follower") f.strategy = FormationStrategy::leader_follower;
  else if (strategy == "consensus") f.strategy = FormationStrategy::consensus;
  else value_error("formation.strategy must be 'leader_follower' or 'consensus' (got '" + strategy + "')");
  for (auto row : o["slots"].cast<py::list>()) f.slots.push_back(to_vec3("formation.slots", row));
  f.leader = o["leader"].cast<std::vector<int>>();
  f.neighbours = o["neighbours"].cast<std::vector<std::vector<int>>>();
  f.coupling = to_scalar("formation.coupling", o["coupling"]);
  f.coupling_damping = to_scalar("formation.coupling_damping", o["coupling_damping"]);
  f.delay_samples = o["delay_samples"].cast<int>();
  f.drop_probability = to_scalar("formation.drop_probability", o["drop_probability"]);
  f.seed = o["seed"].cast<std::uint64_t>();
  f.safety_filter = o["safety_filter"].cast<bool>();
  f.d_min = to_scalar("formation.d_min", o["d_min"]);
  f.margin = to_scalar("formation.margin", o["margin"]);
  f.cbf_rate = to_scalar("formation.cbf_rate", o["cbf_rate"]);
  f.accel_limit = to_scalar("formation.accel_limit", o["accel_limit"]);
  f.sensing_radius = to_scalar("formation.sensing_radius", o["sensing_radius"]);
  f.sidestep_gain = to_scalar("formation.sidestep_gain", o["sidestep_gain"]);
  f.tolerance = to_scalar("formation.tolerance", o["tolerance"]);
  f.metrics_from = to_scalar("formation.metrics_from", o["metrics_from"]);
  raise_if(validate(f, n));
  return f;
}

template <class V> py::array_t<T> array_of(const std::vector<V>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<T>(v[i]);
  return a;
}

}  // namespace

void bind_formation(py::module_& m) {
  m.def(
      "_formation_project",
      [](py::handle u0, const std::vector<std::vector<double>>& a, const std::vector<double>& b) -> py::object {
        if (a.size() != b.size()) value_error("a and b must have one row per constraint");
        std::vector<halfspaces::Halfspace> h;
        for (std::size_t k = 0; k < a.size(); ++k) {
          if (a[k].size() != 3) value_error("each row of a must have 3 numbers");
          h.push_back({Vec3<double>(a[k][0], a[k][1], a[k][2]), b[k]});
        }
        Vec3<double> u;
        if (!halfspaces::project(to_vec3("u0", u0), h, u)) return py::none();
        return to_array<3>(u);
      },
      py::arg("u0"), py::arg("a"), py::arg("b"),
      "The safety filter's exact projection of u0 onto {u : a_k . u >= b_k} (docs/methods.md#safety-filter); None when empty.");
  m.def(
      "_formation_check", [](const py::dict& options, std::size_t n) { params_from(options, n); }, py::arg("options"),
      py::arg("n"), "Raises the ValueError the swarm's validation gives these options (docs/methods.md#formation).");
  m.def(
      "_formation_run",
      [](const std::vector<PyScenario>& scenarios, const std::vector<PyController>& controllers, const PyScenario& plan,
         const py::dict& options, long long log_every) {
        const std::size_t n = scenarios.size();
        if (n == 0 || controllers.size() != n) value_error("formation: one scenario and one controller per vehicle");
        const FormationParams f = params_from(options, n);
        std::vector<Scenario<T>> scs;
        std::vector<Controller<T>> ctls;
        for (std::size_t i = 0; i < n; ++i) {
          Scenario<T> sc = scenarios[i].sc;
          const Check c = validate(sc);
          if (!c) value_error("vehicle " + std::to_string(i) + ": " + c.message);
          const Scenario<T>& s0 = scenarios[0].sc;
          if (sc.dt != s0.dt || sc.duration != s0.duration || sc.control_every != s0.control_every)
            value_error("vehicle " + std::to_string(i) + ": every vehicle's scenario must have the first one's dt, duration and control_every");
          Controller<T> ctl(controllers[i].config, controllers[i].model ? *controllers[i].model : sc.vehicle);
          const Check cc = ctl.validate();
          if (!cc) value_error("vehicle " + std::to_string(i) + ": " + cc.message);
          scs.push_back(sc);
          ctls.push_back(ctl);
        }
        Reference<T> ref = plan.reference.ref;
        FormationResult r;
        {
          py::gil_scoped_release release;
          Swarm swarm(scs, ctls, ref, f);
          r = swarm.run(log_every);
        }
        py::dict out;
        py::list metrics, status;
        for (std::size_t i = 0; i < n; ++i) {
          metrics.append(metrics_dict(r.metrics[i]));
          status.append(r.status[i] == SimStatus::ok ? "ok" : "diverged");
        }
        out["metrics"] = metrics;
        out["status"] = status;
        out["rms_error"] = array_of(r.rms_error);
        out["max_error"] = array_of(r.max_error);
        out["time_in_formation"] = array_of(r.time_in_formation);
        out["formation_time"] = r.formation_time;
        out["min_distance"] = r.min_distance;
        out["min_pair"] = py::make_tuple(r.min_pair_i, r.min_pair_j);
        out["min_time"] = r.min_time;
        out["violations"] = r.violations;
        out["violation_samples"] = r.violation_samples;
        out["filter_active_samples"] = r.filter_active_samples;
        out["infeasible_samples"] = r.infeasible_samples;
        out["first_infeasible_time"] = r.first_infeasible_time;
        out["first_infeasible_vehicle"] = r.first_infeasible_vehicle;
        const py::ssize_t rows = static_cast<py::ssize_t>(r.t.size()), nv = static_cast<py::ssize_t>(n);
        out["t"] = array_of(r.t);
        py::array_t<T> pos({rows, nv, py::ssize_t(3)}), slot({rows, nv, py::ssize_t(3)});
        std::copy(r.positions.begin(), r.positions.end(), pos.mutable_data());
        std::copy(r.slot_positions.begin(), r.slot_positions.end(), slot.mutable_data());
        out["positions"] = pos;
        out["slot_positions"] = slot;
        out["min_distance_log"] = array_of(r.min_distance_log);
        out["filter_active_log"] = array_of(r.filter_active_log);
        return out;
      },
      py::arg("scenarios"), py::arg("controllers"), py::arg("plan"), py::arg("options"), py::arg("log_every") = 0,
      "The swarm of docs/methods.md#formation (use quadsmc.formation, which builds the arguments).");
}

}  // namespace quadsmc_py
