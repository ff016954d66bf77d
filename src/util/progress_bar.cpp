#include "roadmap/util/progress_bar.h"

#include <unistd.h>

#include <cstdio>

namespace roadmap {

ProgressBar::ProgressBar() : tty_(isatty(2)) {}

void ProgressBar::update(const std::string& label, double fraction, const std::string& detail) {
  const int pct = static_cast<int>(fraction * 100);
  const std::string amount = detail.empty() ? std::to_string(pct) + "%" : detail;
  if (tty_) {
    int fill = pct / 4;
    std::fprintf(stderr, "\r%-13s [%.*s%*s] %s", label.c_str(), fill, "#########################", 25 - fill, "",
                 amount.c_str());
    if (pct == 100) std::fputc('\n', stderr);
  } else if (label != last_label_ || pct / 10 != last_decile_) {
    std::fprintf(stderr, "%s %s\n", label.c_str(), amount.c_str());
  }
  last_label_ = label;
  last_decile_ = pct / 10;
  std::fflush(stderr);
}

}  // namespace roadmap
