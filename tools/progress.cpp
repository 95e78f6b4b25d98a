#include "tools/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace volscene {

namespace {

constexpr auto kQuietStart = std::chrono::seconds(1);
// A terminal line is rewritten at most this often.
constexpr auto kRedraw = std::chrono::milliseconds(200);

}  // namespace

ProgressLine::ProgressLine(std::string prefix, bool quiet)
    : prefix_(std::move(prefix)), quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::update(const std::string& what, double fraction) {
  if (quiet_) return;
  const Clock::time_point now = Clock::now();
  if (now - start_ < kQuietStart) return;
  fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  const int percent = static_cast<int>(fraction * 100.0);
  if (terminal_) {
    if (what == lastWhat_ && now - lastShown_ < kRedraw && fraction < 1.0) return;
    std::fprintf(stderr, "\r%s: %s %3d%%\033[K", prefix_.c_str(), what.c_str(), percent);
    open_ = true;
  } else {
    const int tenth = percent / 10;
    if (what == lastWhat_ && tenth == lastTenth_) return;
    std::fprintf(stderr, "%s: %s %d%%\n", prefix_.c_str(), what.c_str(), percent);
    lastTenth_ = tenth;
  }
  std::fflush(stderr);
  lastWhat_ = what;
  lastShown_ = now;
}

void ProgressLine::note(const std::string& line) {
  if (quiet_) return;
  finish();
  std::fprintf(stderr, "%s: %s\n", prefix_.c_str(), line.c_str());
}

void ProgressLine::finish() {
  if (!open_) return;
  std::fputc('\n', stderr);
  open_ = false;
}

}  // namespace volscene
