// SVG drawing shared by the plots: text escaping, number formatting and "nice" axis ticks.
#pragma once

#include <string>
#include <vector>

namespace kinefit::internal {

// text with &, <, >, " escaped for XML text and attributes.
std::string xmlEscape(const std::string& text);

// value with up to `digits` significant digits, no exponent for ordinary magnitudes ("0.25", "120").
std::string shortNumber(double value, int digits = 3);

// About `count` round tick values (1, 2 or 5 times a power of ten) covering [low, high].
std::vector<double> niceTicks(double low, double high, int count);

}  // namespace kinefit::internal
