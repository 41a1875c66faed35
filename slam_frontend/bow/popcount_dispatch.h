// DCSLAM_POPCOUNT_CLONES before a function compiles it twice on x86-64, with
// and without the popcnt instruction, and picks one when the program loads:
// the default (x86-64 baseline) build otherwise calls a slow libgcc popcount
// in every HammingDistance.
#pragma once

// ThreadSanitizer starts after ifunc resolvers run, so no clones under it.
#if defined(__x86_64__) && defined(__GNUC__) &&       \
    (!defined(__clang__) || __clang_major__ >= 14) && \
    !defined(__SANITIZE_THREAD__)
#define DCSLAM_POPCOUNT_CLONES \
  __attribute__((target_clones("popcnt", "default")))
#else
#define DCSLAM_POPCOUNT_CLONES
#endif
