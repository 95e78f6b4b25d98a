#pragma once

// The progress line of long commands on stderr: silent for work that ends within a second,
// then one line that says how far it got, rewritten in place on a terminal and printed
// every tenth otherwise (a log file gets a few lines, not hundreds).
#include <chrono>
#include <string>

namespace volscene {

/// Shows how far a command's work has got on stderr, after its first second.
class ProgressLine {
 public:
  /// `prefix` starts every line ("volscene render"); `quiet` prints nothing at all.
  ProgressLine(std::string prefix, bool quiet);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// `what` ("reading data/head.nrrd") is `fraction` (0..1) done.
  void update(const std::string& what, double fraction);
  /// A line of its own ("[3/40] blobs raycast step 1"), printed whatever the time.
  void note(const std::string& line);
  /// Ends a line being rewritten in place, so that what follows starts on a line of its own.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string prefix_;
  bool quiet_;
  bool terminal_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point lastShown_{};
  std::string lastWhat_;
  int lastTenth_ = -1;
  bool open_ = false;
};

}  // namespace volscene
