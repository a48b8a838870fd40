// Branch-free scans of a run of axis-aligned boxes stored as a structure of arrays (min x, y, z,
// max x, y, z): which hold a point. The survivors' ids are written
// to the front of `hits`, in order. One entry at a time, or 8 per instruction with AVX2 (the
// survivors compacted by a permutation looked up from the 8-bit mask); both give the same hits.
// The arrays must be readable 8 entries past `end`, and `hits` must have room for end - begin + 8.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace vrg {

using BoxArrays = std::array<std::vector<float>, 6>;

int ScanPointScalar(const BoxArrays& box, const int32_t* ids, uint32_t begin, uint32_t end,
                    float px, float py, float pz, int32_t* hits);
int ScanPointAvx2(const BoxArrays& box, const int32_t* ids, uint32_t begin, uint32_t end, float px,
                  float py, float pz, int32_t* hits);

bool CpuHasAvx2();

}  // namespace vrg
