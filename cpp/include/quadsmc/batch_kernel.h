/* The C entry points of a batch kernel shared library (cpp/src/batch_kernel.cpp). The pointers
 * are quadsmc::Scenario<double>, quadsmc::Controller<double> and quadsmc::SimOutcome<double>
 * built by the same compiler and headers; `layout` lets the caller check that. */
#ifndef QUADSMC_BATCH_KERNEL_H
#define QUADSMC_BATCH_KERNEL_H

#include <stddef.h>

#define QUADSMC_BATCH_EXPORT __attribute__((visibility("default")))

#ifdef __cplusplus
extern "C" {
#endif

typedef struct quadsmc_batch_kernel_info {
  const char* path;          /* "baseline", "avx2" or "avx512" */
  int width;                 /* lanes per pack */
  const char* math;          /* where exp, log, sin, ... come from */
  size_t layout;             /* quadsmc::batch_layout_signature() of the kernel's build */
} quadsmc_batch_kernel_info;

typedef const quadsmc_batch_kernel_info* (*quadsmc_batch_kernel_describe_fn)(void);
/* Runs `count` runs that share quadsmc::batch_key(), in packs of `width`, into `outcomes`. */
typedef void (*quadsmc_batch_kernel_run_fn)(const void* const* scenarios, const void* const* controllers, size_t count,
                                            void* outcomes);

/* One run of quadsmc::simulate (ClosedLoop on one vehicle) built with the kernel's flags: on an
 * AVX2 kernel the terminal laws and the plant take their channels as packs (laws.hpp).
 * `sink(ctx, sample)` receives every `log_every`-th quadsmc::LogSample<double>; `controller` is
 * updated to its final state as quadsmc::simulate does. */
typedef void (*quadsmc_batch_kernel_sink_fn)(void* ctx, const void* sample);
typedef void (*quadsmc_batch_kernel_simulate_fn)(const void* scenario, void* controller, long long log_every,
                                                 quadsmc_batch_kernel_sink_fn sink, void* ctx, void* outcome);

#ifdef __cplusplus
}
#endif

#endif
