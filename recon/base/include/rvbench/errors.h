#pragma once
// Typed exceptions used at every public boundary of rvbench.
//
// InvalidInputError: the caller's data or parameters are wrong (a file, frame,
//   slice or field is named in the message).
// IoError: a file could not be read or written.
// AlgorithmError: valid input on which an algorithm could not produce a valid
//   result (for example a graph cut that yields no closed surface).
#include <stdexcept>
#include <string>

namespace rvbench {

class InvalidInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class AlgorithmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rvbench
