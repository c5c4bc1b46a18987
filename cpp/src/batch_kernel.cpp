// One batch kernel: the batch engine (quadsmc/batch.hpp) instantiated on the pack width of one
// instruction set, built as its own shared library with that ISA's flags (CMakeLists.txt) and
// loaded by the Python module only on a CPU that has the ISA (docs/design.md#instruction-sets). Everything
// in it is hidden except the two C entry points, so no ISA-specific copy of an inline function
// can be picked up by code that runs on a CPU without that ISA.
#include "quadsmc/batch.hpp"
#include "quadsmc/batch_kernel.h"

#ifndef QUADSMC_BATCH_WIDTH
#error "QUADSMC_BATCH_WIDTH (2, 4 or 8) must be defined"
#endif
#ifndef QUADSMC_BATCH_PATH
#error "QUADSMC_BATCH_PATH (the path's name) must be defined"
#endif

namespace {
using Pack = quadsmc::simd::Pack<QUADSMC_BATCH_WIDTH>;
const quadsmc_batch_kernel_info info = {QUADSMC_BATCH_PATH, QUADSMC_BATCH_WIDTH, quadsmc::simd::detail::Math<QUADSMC_BATCH_WIDTH>::library,
                                        quadsmc::batch_layout_signature()};
}  // namespace

extern "C" QUADSMC_BATCH_EXPORT const quadsmc_batch_kernel_info* quadsmc_batch_kernel_describe(void) { return &info; }

extern "C" QUADSMC_BATCH_EXPORT void quadsmc_batch_kernel_run(const void* const* scenarios, const void* const* controllers,
                                                                  size_t count, void* outcomes) {
  quadsmc::run_packed<Pack>(reinterpret_cast<const quadsmc::Scenario<double>* const*>(scenarios),
                            reinterpret_cast<const quadsmc::Controller<double>* const*>(controllers), count,
                            static_cast<quadsmc::SimOutcome<double>*>(outcomes));
}

extern "C" QUADSMC_BATCH_EXPORT void quadsmc_batch_kernel_simulate(const void* scenario, void* controller, long long log_every,
                                                                       quadsmc_batch_kernel_sink_fn sink, void* ctx, void* outcome) {
  auto& ctl = *static_cast<quadsmc::Controller<double>*>(controller);
  const auto forward = [sink, ctx](const quadsmc::LogSample<double>& sample) { sink(ctx, &sample); };
  *static_cast<quadsmc::SimOutcome<double>*>(outcome) =
      quadsmc::simulate(*static_cast<const quadsmc::Scenario<double>*>(scenario), ctl, forward, log_every);
}
