// The median the fit's own statistics use: the upper of the two middle values for an even count
// (nth_element, no sort), 0 for no values. The bench tables use bench_text.hpp's median, which
// averages the two middle values and is NaN for none, as a table should show it.
#pragma once

#include <algorithm>
#include <vector>

namespace kinefit::internal {

inline double upperMedian(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace kinefit::internal
