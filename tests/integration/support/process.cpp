#include "process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

extern char** environ;

namespace beckon::itest {
namespace {

std::atomic<int> g_counter{0};

std::vector<std::string> merged_environment(const std::vector<std::string>& extra) {
  std::map<std::string, std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string s = *e;
    env[s.substr(0, s.find('='))] = s;
  }
  for (const std::string& s : extra) env[s.substr(0, s.find('='))] = s;
  std::vector<std::string> out;
  for (auto& [k, v] : env) out.push_back(v);
  return out;
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./=:,+") ==
                        std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

// --- TempDir ---------------------------------------------------------------------------------
TempDir::~TempDir() {
  if (::testing::Test::HasFailure()) {
    std::cerr << "[ keeping  ] " << path() << " (the test failed)\n";
    keep();
  }
}

// --- Process ---------------------------------------------------------------------------------
Process::Process(std::vector<std::string> argv, const fs::path& output_dir, SpawnOptions options)
    : argv_(std::move(argv)) {
  const int n = g_counter++;
  const std::string stem = fs::path(argv_.at(0)).filename().string() + "-" + std::to_string(::getpid()) + "-" +
                           std::to_string(n);
  out_path_ = output_dir / (stem + ".out");
  err_path_ = output_dir / (stem + ".err");

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  int pipe_fds[2] = {-1, -1};
  if (options.stdin_pipe) {
    if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  }
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!options.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, options.cwd.c_str());

  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGPIPE, SIGHUP, SIGCHLD}) sigaddset(&defaults, s);
  sigemptyset(&empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);

  std::vector<char*> args;
  for (std::string& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  std::vector<std::string> env = merged_environment(options.env);
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  const int rc = ::posix_spawnp(&pid_, args[0], &actions, &attr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (options.stdin_pipe) {
    ::close(pipe_fds[0]);
    stdin_fd_ = pipe_fds[1];
  }
  if (rc != 0) {
    if (stdin_fd_ >= 0) ::close(stdin_fd_);
    throw std::runtime_error("cannot start " + argv_[0] + ": " + std::strerror(rc));
  }
}

Process::~Process() {
  close_stdin();
  if (!exit_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    reap(true);
  }
}

std::string Process::out() const { return read_file(out_path_); }
std::string Process::err() const { return read_file(err_path_); }

std::string Process::describe() const {
  std::ostringstream s;
  s << "$";
  for (const std::string& a : argv_) s << " " << shell_quote(a);
  s << "\n";
  if (!exit_) s << "(still running)\n";
  else if (exit_->signal) s << "(killed by signal " << exit_->signal << ")\n";
  else s << "(exit code " << exit_->code << ")\n";
  std::string o = out(), e = err();
  constexpr std::size_t kMax = 6000;  // the tail is what matters
  if (o.size() > kMax) o = "..." + o.substr(o.size() - kMax);
  if (e.size() > kMax) e = "..." + e.substr(e.size() - kMax);
  s << "--- stdout ---\n" << o << "--- stderr ---\n" << e << "--------------\n";
  return s.str();
}

void Process::write_stdin(const std::string& text) {
  if (stdin_fd_ < 0) throw std::logic_error("process has no stdin pipe");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(stdin_fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error("write to stdin failed: " + std::string(std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
}

void Process::close_stdin() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
}

void Process::send_signal(int sig) {
  if (!exit_ && pid_ > 0) ::kill(pid_, sig);
}

bool Process::reap(bool block) {
  if (exit_) return true;
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r != pid_) return false;
  Exit e;
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  exit_ = e;
  return true;
}

bool Process::running() { return !reap(false); }

std::optional<Exit> Process::wait(double timeout_s) {
  wait_until([&] { return reap(false); }, timeout_s);
  return exit_;
}

// --- helpers ---------------------------------------------------------------------------------
RunResult run(const std::vector<std::string>& argv, const fs::path& output_dir, double timeout_s,
              SpawnOptions options) {
  Process p(argv, output_dir, std::move(options));
  RunResult r;
  if (!p.wait(timeout_s)) {
    r.timed_out = true;
    p.send_signal(SIGKILL);
    p.wait(10);
  }
  r.exit = p.exit_status().value_or(Exit{});
  r.out = p.out();
  r.err = p.err();
  r.description = p.describe();
  if (r.timed_out) r.description += "(killed: still running after " + std::to_string(timeout_s) + " s)\n";
  return r;
}

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace beckon::itest
