// The study engines (docs/design.md#instruction-sets): the batch kernels, one shared library per instruction
// set loaded only where the CPU runs it, and the batch runner over worker threads.
#include "common.hpp"

namespace quadsmc_py {



/// Runs many (scenario, controller) pairs over worker threads with the GIL released. Each run
/// is independent (its own copies, its own seeded noise), so the results do not depend on the
/// number of workers. Returns one dict per run: status, reason, stop time and the metrics.
// ---------------------------------------------------------------------------------------------
// Batch engine paths (docs/design.md#instruction-sets): one shared library per instruction set, loaded only on
// a CPU that has it. The scalar engine is always there.

struct BatchPath {
  std::string name;
  int width = 1;
  bool cpu = false;     // this CPU can run it
  bool loaded = false;  // its library was found and matches this module's layout
  std::string math, detail;
  quadsmc_batch_kernel_run_fn run = nullptr;
  quadsmc_batch_kernel_simulate_fn simulate = nullptr;  // single runs with channel packs (AVX2 kernels)
};

bool cpu_supports(const std::string& name) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (name == "baseline") return true;
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (name == "avx2") return avx2;
  if (name == "avx512")
    return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512bw");
#else
  (void)name;
#endif
  return false;
}

std::string module_directory() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&cpu_supports), &info) == 0 || !info.dli_fname) return ".";
  std::string file = info.dli_fname;
  const std::size_t slash = file.rfind('/');
  return slash == std::string::npos ? "." : file.substr(0, slash);
}

const std::vector<BatchPath>& batch_paths() {
  static const std::vector<BatchPath> paths = [] {
    std::vector<BatchPath> out;
    const std::string dir = module_directory();
    const std::pair<const char*, int> known[] = {{"baseline", 2}, {"avx2", 4}, {"avx512", 8}};
    for (const auto& [name, width] : known) {
      BatchPath p;
      p.name = name;
      p.width = width;
      p.cpu = cpu_supports(name);
      if (!p.cpu) {
        p.detail = "this CPU lacks the instructions";
        out.push_back(p);
        continue;
      }
      const std::string file = dir + "/_batch_" + name + ".so";
      void* h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        const char* e = dlerror();
        p.detail = std::string("not built or not loadable (") + (e ? e : file.c_str()) + ")";
        out.push_back(p);
        continue;
      }
      auto describe = reinterpret_cast<quadsmc_batch_kernel_describe_fn>(dlsym(h, "quadsmc_batch_kernel_describe"));
      auto run = reinterpret_cast<quadsmc_batch_kernel_run_fn>(dlsym(h, "quadsmc_batch_kernel_run"));
      if (!describe || !run) {
        p.detail = file + " lacks the kernel entry points";
      } else if (describe()->layout != batch_layout_signature() || describe()->width != width) {
        p.detail = file + " was built with other headers or flags (layout differs)";
      } else {
        p.loaded = true;
        p.math = describe()->math;
        p.run = run;
        if (width >= 4) p.simulate = reinterpret_cast<quadsmc_batch_kernel_simulate_fn>(dlsym(h, "quadsmc_batch_kernel_simulate"));
        p.detail = "ok";
      }
      out.push_back(p);  // a loaded library stays loaded for the life of the process
    }
    return out;
  }();
  return paths;
}

/// The engine a study uses: "scalar" or a batch path. `requested` is "auto", "scalar" or a
/// path's name; "auto" takes QUADSMC_SIMD when set, else the widest path this machine runs.
const BatchPath* choose_engine(std::string requested) {
  const std::string allowed = "'auto', 'scalar', 'baseline', 'avx2' or 'avx512'";
  if (requested == "auto") {
    const char* env = std::getenv("QUADSMC_SIMD");
    if (env && env[0]) {
      requested = env;
      if (requested != "auto" && requested != "scalar" && requested != "baseline" && requested != "avx2" && requested != "avx512")
        value_error("QUADSMC_SIMD must be " + allowed + " (got '" + requested + "')");
    }
  }
  if (requested == "scalar") return nullptr;
  const auto& paths = batch_paths();
  if (requested == "auto") {
    for (auto it = paths.rbegin(); it != paths.rend(); ++it)
      if (it->loaded) return &*it;
    return nullptr;
  }
  for (const auto& p : paths) {
    if (p.name != requested) continue;
    if (!p.loaded) value_error("engine '" + requested + "' cannot run here: " + p.detail);
    return &p;
  }
  value_error("engine must be " + allowed + " (got '" + requested + "')");
}

/// The kernel one simulate() runs on. Both wide kernels run one vehicle with the same 4-lane
/// channel packs, and the AVX2 build does it 4–7 % faster than the AVX-512 one on every law here
/// (docs/performance.md), so "auto" takes AVX2 for a single run unless QUADSMC_SIMD names a path.
const BatchPath* single_run_path(const std::string& engine) {
  const BatchPath* p = choose_engine(engine);
  const char* env = std::getenv("QUADSMC_SIMD");
  if (p && engine == "auto" && !(env && env[0]) && p->name == "avx512")
    for (const auto& q : batch_paths())
      if (q.name == "avx2" && q.loaded && q.simulate) return &q;
  return p;
}

quadsmc_batch_kernel_simulate_fn single_run_kernel(const std::string& engine) {
  const BatchPath* p = single_run_path(engine);
  return p ? p->simulate : nullptr;
}

py::list engines_info() {
  py::list out;
  py::dict scalar;
  scalar["name"] = "scalar";
  scalar["width"] = 1;
  scalar["available"] = true;
  scalar["math"] = "libm";
  scalar["detail"] = "ok";
  scalar["single_run"] = true;
  out.append(scalar);
  for (const auto& p : batch_paths()) {
    py::dict d;
    d["name"] = p.name;
    d["width"] = p.width;
    d["available"] = p.loaded;
    d["math"] = p.math;
    d["detail"] = p.detail;
    d["single_run"] = p.simulate != nullptr;  // simulate() runs on it (AVX2 kernels: channel packs)
    out.append(d);
  }
  return out;
}

std::string engine_name(const std::string& requested, bool single_run) {
  const BatchPath* p = single_run ? single_run_path(requested) : choose_engine(requested);
  if (single_run && p && !p->simulate) p = nullptr;  // the baseline kernel has no single-run entry
  return p ? p->name : "scalar";
}

py::list run_batch(const std::vector<PyScenario>& scenarios, const std::vector<PyController>& controllers, int workers,
                   py::object progress, const std::string& engine) {
  if (scenarios.size() != controllers.size()) value_error("run_batch: one controller per scenario is needed");
  if (workers < 1 || workers > 256) value_error("workers must be an integer in [1, 256] (got " + std::to_string(workers) + ")");
  const BatchPath* path = choose_engine(engine);
  const std::size_t n = scenarios.size();
  std::vector<Scenario<T>> scs(n);
  std::vector<Controller<T>> ctls(n);
  for (std::size_t i = 0; i < n; ++i) {  // validate everything before any run starts
    scs[i] = scenarios[i].sc;
    scs[i].reference = scenarios[i].reference.ref;
    Check c = validate(scs[i]);
    if (!c) value_error("run " + std::to_string(i) + ": " + c.message);
    ctls[i] = Controller<T>(controllers[i].config, controllers[i].model ? *controllers[i].model : scs[i].vehicle);
    c = ctls[i].validate();
    if (!c) value_error("run " + std::to_string(i) + ": " + c.message);
  }
  // Work items: one run each (scalar), or one pack of runs sharing a batch key, in run order.
  std::vector<std::vector<std::size_t>> items;
  if (!path) {
    for (std::size_t i = 0; i < n; ++i) items.push_back({i});
  } else {
    std::map<BatchKey, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < n; ++i) groups[batch_key(scs[i], ctls[i])].push_back(i);
    for (const auto& [key, idx] : groups)
      for (std::size_t first = 0; first < idx.size(); first += static_cast<std::size_t>(path->width))
        items.emplace_back(idx.begin() + first, idx.begin() + std::min(idx.size(), first + static_cast<std::size_t>(path->width)));
  }
  std::vector<SimOutcome<T>> out(n);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex finished_mutex;  // the last worker to finish wakes the watching thread at once
  std::condition_variable finished;
  bool interrupted = false;
  std::size_t reported = 0;
  {
    py::gil_scoped_release release;
    auto work = [&] {
      std::vector<const void*> sp, cp;
      std::vector<SimOutcome<T>> part;
      for (std::size_t w = next++; w < items.size() && !stop; w = next++) {
        const auto& idx = items[w];
        if (!path) {
          out[idx[0]] = simulate(scs[idx[0]], ctls[idx[0]], NoLog{}, std::numeric_limits<long long>::max());
        } else {
          sp.clear();
          cp.clear();
          for (std::size_t i : idx) sp.push_back(&scs[i]), cp.push_back(&ctls[i]);
          part.assign(idx.size(), SimOutcome<T>{});
          path->run(sp.data(), cp.data(), idx.size(), part.data());
          for (std::size_t j = 0; j < idx.size(); ++j) out[idx[j]] = part[j];
        }
        if ((done += idx.size()) >= n) {
          std::lock_guard<std::mutex> lock(finished_mutex);
          finished.notify_all();
        }
      }
    };
    std::vector<std::thread> pool;
    const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(workers), std::max<std::size_t>(items.size(), 1)));
    for (int w = 0; w < k; ++w) pool.emplace_back(work);
    // This thread keeps the interpreter responsive while the pool works: it reports progress and
    // looks for Ctrl-C (or a signal handler's exception) every 50 ms; on one, the workers finish
    // the run or pack in hand and take no other, so the batch stops within about one pack. The
    // last run's end wakes it at once, so a small batch does not wait out the 50 ms.
    while (done.load() < n && !interrupted) {
      {
        std::unique_lock<std::mutex> lock(finished_mutex);
        finished.wait_for(lock, std::chrono::milliseconds(50), [&] { return done.load() >= n; });
      }
      if (done.load() >= n) break;
      py::gil_scoped_acquire hold;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        stop = true;
        break;
      }
      const std::size_t d = done.load();
      if (!progress.is_none() && d != reported) {
        try {
          progress(d - reported);
        } catch (py::error_already_set& e) {  // the callback raised: stop the same way
          e.restore();
          interrupted = true;
          stop = true;
          break;
        }
        reported = d;
      }
    }
    for (auto& t : pool) t.join();
  }
  if (!interrupted && !progress.is_none() && done.load() != reported) progress(done.load() - reported);
  if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals raised
  py::list result;
  for (std::size_t i = 0; i < n; ++i) {
    py::dict r;
    r["status"] = out[i].status == SimStatus::ok ? "ok" : "diverged";
    r["status_detail"] = to_string(out[i].reason);
    r["stop_time"] = out[i].stop_time;
    r["engine"] = path ? path->name : std::string("scalar");  // which engine computed it, kept with the result
    r["metrics"] = metrics_dict(out[i].metrics);
    result.append(r);
  }
  return result;
}


}  // namespace quadsmc_py
