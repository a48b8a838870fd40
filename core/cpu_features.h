// What the CPU can do, for code with a vector path and a scalar one.
#pragma once

#include <cpuid.h>

namespace vrg {

// F16C (half-float conversion) with AVX usable: cpuid leaf 1's ECX bit 29, and the compiler's AVX
// check (which also asks the OS). GCC's __builtin_cpu_supports("f16c") is not in clang 14.
inline bool CpuHasF16c() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return false;
  return (ecx & bit_F16C) != 0 && __builtin_cpu_supports("avx");
}

}  // namespace vrg
