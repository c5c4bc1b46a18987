// Whether this translation unit takes one vehicle's three channels (the laws' axes, the plant's
// Euler angles) as the lanes of one AVX2 pack (docs/design.md#channel-packs): with glibc's vector math,
// AVX2 and FMA. The laws and the plant both read it; neither depends on the other for it.
#pragma once

#if defined(QUADSMC_LIBMVEC) && defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#define QUADSMC_CHANNEL_PACKS 1
#include "simd_pack.hpp"
#endif
