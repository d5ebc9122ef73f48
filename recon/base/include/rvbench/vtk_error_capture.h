#pragma once
// VTK's readers report a malformed file on VTK's output window (a coloured
// log line on stderr) and return an empty or partial data set. While a
// VtkErrorCapture lives, the errors of its thread are kept instead (and VTK's
// logger is quiet), so that the caller can throw them inside an exception.
#include <string>

namespace rvbench {

class VtkErrorCapture {
 public:
  VtkErrorCapture();
  ~VtkErrorCapture();
  VtkErrorCapture(const VtkErrorCapture&) = delete;
  VtkErrorCapture& operator=(const VtkErrorCapture&) = delete;
  /// The first error text of this thread since construction, without VTK's
  /// source-file prefix; empty when none.
  std::string error() const;
};

}  // namespace rvbench
