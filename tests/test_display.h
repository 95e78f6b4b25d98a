#pragma once
// An X display for the tests that open GLFW windows: Xvfb started on a free display
// number, and LeakSanitizer paused around GLX's per-process state.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

extern char** environ;

namespace volscene {

/// Starts an X server on a free display number; display() is empty when none started.
class Xvfb {
 public:
  explicit Xvfb(const char* screen = "320x240x24") {
    for (int display = 91; display < 99 && pid_ == 0; ++display) {
      if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(display))) continue;
      std::string name = ":" + std::to_string(display);
      const char* argv[] = {"Xvfb", name.c_str(), "-screen", "0",
                            screen, "-nolisten",  "tcp",     nullptr};
      pid_t pid = 0;
      if (posix_spawnp(&pid, "Xvfb", nullptr, nullptr, const_cast<char* const*>(argv), environ) !=
          0)
        return;
      for (int wait = 0; wait < 50; ++wait) {
        if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(display))) {
          pid_ = pid;
          display_ = name;
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
  }
  ~Xvfb() {
    if (pid_ == 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = 0;
  std::string display_;
};

/// GLX allocates per-process state in libraries that glfwTerminate unloads, so
/// LeakSanitizer can neither free nor name them: its checks pause while one is alive.
struct GlxLeakCheckOff {
#if defined(__SANITIZE_ADDRESS__)
  GlxLeakCheckOff() {
    __lsan_disable();
  }
  ~GlxLeakCheckOff() {
    __lsan_enable();
  }
#endif
};

}  // namespace volscene
