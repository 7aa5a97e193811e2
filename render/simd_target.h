// Regions of a source file compiled for a wider instruction set than the build's baseline
// (the packet walk's AVX2 and AVX-512 parts, the line test's lanes), for GCC and Clang alike:
//
//   PHOTIC_TARGET_AVX512_BEGIN
//   ... functions (and the lambdas in them) that may use AVX-512 ...
//   PHOTIC_TARGET_END
//
// GCC takes `#pragma GCC target`; Clang ignores that pragma, so there each function of the
// region gets the target attribute by `#pragma clang attribute`. Code in a region runs only
// where the CPU has the set (its callers check __builtin_cpu_supports). The regions also
// silence the warnings both compilers give of such code: -Wpsabi (vector arguments across
// ABIs) and GCC 12's -Wmaybe-uninitialized of AVX-512 intrinsics that start from
// _mm512_undefined_ps() (GCC bug 105593).
#pragma once

#if defined(__clang__)
#define PHOTIC_TARGET_BEGIN_(set) \
  _Pragma("clang diagnostic push") _Pragma("clang diagnostic ignored \"-Wpsabi\"") _Pragma(set)
#define PHOTIC_TARGET_AVX2_BEGIN \
  PHOTIC_TARGET_BEGIN_(          \
      "clang attribute push(__attribute__((target(\"avx2,bmi,bmi2,popcnt\"))), apply_to = function)")
// (_Pragma takes one string literal, not several to be joined.)
// clang-format off
#define PHOTIC_TARGET_AVX512_BEGIN \
  PHOTIC_TARGET_BEGIN_("clang attribute push(__attribute__((target(\"avx512f,avx512dq,avx512bw,avx512vl,avx2,bmi,bmi2,popcnt\"))), apply_to = function)")
// clang-format on
#define PHOTIC_TARGET_END _Pragma("clang attribute pop") _Pragma("clang diagnostic pop")
#elif defined(__GNUC__)
#define PHOTIC_TARGET_BEGIN_(set)                                         \
  _Pragma("GCC push_options") _Pragma(set) _Pragma("GCC diagnostic push") \
      _Pragma("GCC diagnostic ignored \"-Wpsabi\"")                       \
          _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define PHOTIC_TARGET_AVX2_BEGIN PHOTIC_TARGET_BEGIN_("GCC target(\"avx2,bmi,bmi2,popcnt\")")
#define PHOTIC_TARGET_AVX512_BEGIN \
  PHOTIC_TARGET_BEGIN_("GCC target(\"avx512f,avx512dq,avx512bw,avx512vl,avx2,bmi,bmi2,popcnt\")")
#define PHOTIC_TARGET_END _Pragma("GCC diagnostic pop") _Pragma("GCC pop_options")
#endif
