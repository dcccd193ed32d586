// Spawning the beckon CLI from tests: posix_spawn, output captured to files (no pipe can fill
// up and stall a child), optional stdin pipe, exit status, signals, polling with timeouts.
#pragma once

#include "beckon/files/files.hpp"

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace beckon::itest {

namespace fs = std::filesystem;

// A fresh directory, removed afterwards unless the current test failed (then its path is
// printed so the logs and configs inside can be looked at).
class TempDir : public files::TempDir {
 public:
  TempDir() : files::TempDir("beckon-itest") {}
  ~TempDir();
};

struct SpawnOptions {
  std::vector<std::string> env;  // "NAME=value" added to (or replacing in) this process's environment
  bool stdin_pipe = false;       // false: stdin is /dev/null
  fs::path cwd;                  // empty: inherit
};

// How a process ended: exited with a code, or killed by a signal.
struct Exit {
  int code = -1;    // exit code, or -1 when signalled
  int signal = 0;   // terminating signal, 0 when it exited
  bool exited() const { return signal == 0 && code >= 0; }
};

class Process {
 public:
  Process(std::vector<std::string> argv, const fs::path& output_dir, SpawnOptions options = {});
  ~Process();  // SIGKILLs and reaps the child if it still runs
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  std::string out() const;  // everything written to stdout so far
  std::string err() const;
  // Command line, status, stdout and stderr, for assertion messages.
  std::string describe() const;

  void write_stdin(const std::string& text);
  void close_stdin();
  void send_signal(int sig);

  bool running();
  // Waits up to timeout_s for the process to end; nullopt when it is still running.
  std::optional<Exit> wait(double timeout_s);
  const std::optional<Exit>& exit_status() const { return exit_; }

 private:
  bool reap(bool block);

  std::vector<std::string> argv_;
  fs::path out_path_, err_path_;
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  std::optional<Exit> exit_;
};

// Runs to completion (killed after timeout_s); the result keeps the output.
struct RunResult {
  Exit exit;
  bool timed_out = false;
  std::string out, err, description;
};
RunResult run(const std::vector<std::string>& argv, const fs::path& output_dir, double timeout_s = 60,
              SpawnOptions options = {});

// Polls pred every 50 ms until it holds or timeout_s passes; returns whether it held.
bool wait_until(const std::function<bool()>& pred, double timeout_s);

std::string read_file(const fs::path& file);
std::vector<std::string> lines(const std::string& text);
bool contains(const std::string& text, const std::string& part);

}  // namespace beckon::itest
