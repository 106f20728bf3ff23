#pragma once
// The median of timings and other samples (benchmarks, the simulator's frame statistics).
#include <algorithm>
#include <vector>

namespace sonovox {

// 0 for no samples; the mean of the two middle values for an even count.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (*std::max_element(v.begin(), v.begin() + h) + upper);
}

}  // namespace sonovox
