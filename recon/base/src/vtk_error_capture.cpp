#include "rvbench/vtk_error_capture.h"

#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>

#include <cctype>
#include <mutex>

namespace rvbench {

namespace {

// VTK's readers report a malformed file on VTK's output window (a coloured
// log line) and return an empty data set. While a capture lives, this
// window keeps the first error of the capturing thread instead; otherwise it
// passes everything on to the default window.
thread_local bool t_capturing = false;
thread_local std::string t_first_error;

class CapturingOutputWindow : public vtkOutputWindow {
 public:
  static CapturingOutputWindow* New();
  void DisplayText(const char* text) override {
    if (t_capturing) {
      if (t_first_error.empty() && text) t_first_error = text;
      return;
    }
    vtkOutputWindow::DisplayText(text);
  }
  vtkTypeMacro(CapturingOutputWindow, vtkOutputWindow)
};
vtkStandardNewMacro(CapturingOutputWindow);

// VTK's logger also prints errors on stderr by itself: it is quiet while any
// thread captures (the error reaches the user inside the exception instead).
std::mutex g_logger_mutex;
int g_active_captures = 0;
vtkLogger::Verbosity g_saved_verbosity = vtkLogger::VERBOSITY_ERROR;

}  // namespace

VtkErrorCapture::VtkErrorCapture() {
  static std::once_flag once;
  std::call_once(once, [] {
    vtkNew<CapturingOutputWindow> window;
    vtkOutputWindow::SetInstance(window);
  });
  t_capturing = true;
  t_first_error.clear();
  std::lock_guard<std::mutex> lock(g_logger_mutex);
  if (g_active_captures++ == 0) {
    g_saved_verbosity = vtkLogger::GetCurrentVerbosityCutoff();
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  }
}

VtkErrorCapture::~VtkErrorCapture() {
  t_capturing = false;
  std::lock_guard<std::mutex> lock(g_logger_mutex);
  if (--g_active_captures == 0) vtkLogger::SetStderrVerbosity(g_saved_verbosity);
}

std::string VtkErrorCapture::error() const {
  std::string e = t_first_error;
  if (auto k = e.find("): "); k != std::string::npos) e = e.substr(k + 3);
  while (!e.empty() && std::isspace(static_cast<unsigned char>(e.back()))) e.pop_back();
  return e;
}

}  // namespace rvbench
