// kinefit's one exception type: every bad input ends in a kinefit::Error whose message is a
// single line naming the file, row or frame and what was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace kinefit {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kinefit
