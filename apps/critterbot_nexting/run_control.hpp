#pragma once
// What the main job needs from the process around it: a progress bar, a fresh run folder, a clean stop
// on Ctrl-C or SIGTERM, running the figure script, and the peak memory.

#include <fcntl.h>
#include <pthread.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "run_report.hpp"

namespace critterbot_nexting {

using clock_type = std::chrono::steady_clock;

/// A progress bar on stderr with steps/s and the time left; plain lines when stderr is not a terminal.
/// Given a `report` (python -m nexting's tqdm), it calls that instead of drawing.
class progress_bar {
 public:
  progress_bar(long total, bool enabled, std::function<void(long, long)> report = {})
      : total_(total), enabled_(enabled), tty_(isatty(fileno(stderr)) != 0), report_(std::move(report)) {}
  void update(long done) {
    if (!enabled_) return;
    const auto now = clock_type::now();
    const auto every = std::chrono::milliseconds(report_ ? 100 : tty_ ? 200 : 10000);
    if (done < total_ && now - last_ < every) return;
    last_ = now;
    if (report_) {
      report_(done, total_);
      return;
    }
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double rate = done / std::max(seconds, 1e-9), eta = (total_ - done) / std::max(rate, 1e-9);
    const int width = 30, filled = static_cast<int>(width * done / total_);
    std::fprintf(stderr, "%s[%s%s] %3ld%% %ld/%ld steps  %.0f steps/s  ETA %s%s", tty_ ? "\r" : "",
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), 100 * done / total_, done,
                 total_, rate, format_duration(eta).c_str(), tty_ ? "" : "\n");
    if (done == total_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  long total_;
  bool enabled_, tty_;
  std::function<void(long, long)> report_;
  clock_type::time_point start_ = clock_type::now(), last_{};
};

/// A new folder below `out` named by the date and time, with -2, -3, ... when runs start in the same
/// second. The folder is made here (mkdir fails if it exists), so two runs never claim the same one.
inline std::filesystem::path new_timestamped_folder(const std::filesystem::path& out) {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::filesystem::create_directories(out);
  for (int k = 1;; ++k) {
    const std::filesystem::path folder = out / (k == 1 ? std::string(text) : std::string(text) + "-" + std::to_string(k));
    if (std::filesystem::create_directory(folder)) return folder;
  }
}

// --- Ctrl-C and SIGTERM: the loop stops at a step boundary and the run folder is left whole -----------

/// The signal that asked the run to stop (SIGINT or SIGTERM), 0 while none has; only the handler sets it.
inline volatile std::sig_atomic_t stop_signal = 0;

extern "C" inline void on_stop_signal(int signal) {
  if (stop_signal != 0) {  // a second one: stop at once (signal and raise are async-signal-safe)
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  stop_signal = signal;
  // Said at once (write is async-signal-safe), so that nobody presses again while the folder is saved.
  static const char said[] = "\ncritterbot_nexting: stopping at the next step boundary and saving the run folder; "
                             "a second signal ends the program (once the folder is saved, if that has begun)\n";
  const ssize_t ignored = ::write(STDERR_FILENO, said, sizeof said - 1);
  (void)ignored;
}

/// While it lives, SIGINT and SIGTERM wait (blocked, and delivered when it ends): around a checkpoint's
/// and the manifest's writes, so that a second signal cannot end the program in the middle of one.
class deferred_signals {
 public:
  deferred_signals() {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop, &previous_);
  }
  ~deferred_signals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  deferred_signals(const deferred_signals&) = delete;
  deferred_signals& operator=(const deferred_signals&) = delete;

 private:
  sigset_t previous_{};
};

/// While the run goes, SIGINT and SIGTERM only set stop_signal (a signal ignored at start stays ignored).
/// Without SA_RESTART: a blocking call (the open of a FIFO that waits for its writer, a read) returns
/// EINTR, so that the code around it sees the stop instead of waiting on.
class stop_signals {
 public:
  stop_signals() {
    stop_signal = 0;  // a run of its own (python -m nexting may run several in one process)
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    for (int k = 0; k < 2; ++k) {
      sigaction(signals_[k], nullptr, &previous_[k]);
      if (previous_[k].sa_handler != SIG_IGN) sigaction(signals_[k], &action, nullptr);
    }
  }
  /// From here on a signal ends the program at once, as before the loop.
  void restore() {
    for (int k = 0; k < 2; ++k) sigaction(signals_[k], &previous_[k], nullptr);
  }
  ~stop_signals() { restore(); }

 private:
  int signals_[2] = {SIGINT, SIGTERM};
  struct sigaction previous_[2] {};
};

/// While it lives, this process's stdout and stderr go to /dev/null (for one piece of work that must
/// say nothing; they are restored after).
class silenced_output {
 public:
  silenced_output() {
    std::fflush(stdout);
    std::fflush(stderr);
    const int null = open("/dev/null", O_WRONLY);
    for (int k = 0; k < 2; ++k) {
      saved_[k] = dup(k + 1);
      if (null >= 0) dup2(null, k + 1);
    }
    if (null >= 0) close(null);
  }
  ~silenced_output() {
    std::fflush(stdout);
    std::fflush(stderr);
    for (int k = 0; k < 2; ++k)
      if (saved_[k] >= 0) {
        dup2(saved_[k], k + 1);
        close(saved_[k]);
      }
  }
  silenced_output(const silenced_output&) = delete;
  silenced_output& operator=(const silenced_output&) = delete;

 private:
  int saved_[2] = {-1, -1};
};

/// Runs a program with these arguments, without a shell (a folder name may hold quotes or spaces); true
/// when it exits with 0.
inline bool run_program(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

inline double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace critterbot_nexting
