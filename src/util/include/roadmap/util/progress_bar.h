// The one progress display of the tools, on stderr: a bar on a terminal, one line per
// tenth (and per stage) otherwise. Not thread-safe: call from one thread.
#pragma once

#include <string>

namespace roadmap {

class ProgressBar {
 public:
  ProgressBar();
  // `fraction` in [0, 1] of the stage `label`; `detail` replaces the percentage when given ("12/40").
  void update(const std::string& label, double fraction, const std::string& detail = "");

 private:
  bool tty_;
  std::string last_label_;
  int last_decile_ = -1;
};

}  // namespace roadmap
