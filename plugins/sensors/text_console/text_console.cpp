// text.console: typed commands become utterances, one per line, from a file, stdin, or a
// ROS 2 std_msgs/String topic.
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "beckon/plugin.hpp"

namespace {

constexpr std::string_view kBlank = " \t\r\n\v\f";
constexpr int kStdinPollMs = 100;  // how promptly the stdin reader notices a stop request

// The utterance a line stands for: trimmed; nothing for blank lines and '#' comments.
std::optional<std::string> utterance_text(std::string_view line) {
  const std::size_t first = line.find_first_not_of(kBlank);
  if (first == std::string_view::npos) return std::nullopt;
  const std::size_t last = line.find_last_not_of(kBlank);
  const std::string_view text = line.substr(first, last - first + 1);
  if (text.front() == '#') return std::nullopt;
  return std::string(text);
}

// One utterance of a command file, and the extra time to wait after it (`@pause N` lines).
struct FileLine {
  std::string text;
  double pause_after = 0;  // s, on top of the interval
};
struct CommandFile {
  double leading_pause = 0;  // s, @pause lines before the first utterance (added to start_delay)
  std::vector<FileLine> lines;
};

// "@pause 8" -> 8; throws naming the file and line for any other '@' line.
double pause_seconds(std::string_view directive, const std::string& path, int line_no) {
  const auto bad = [&](const std::string& why) {
    return std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  const std::string_view word = directive.substr(0, directive.find_first_of(kBlank));
  if (word != "@pause")
    throw bad("unknown directive '" + std::string(directive) + "' (the one directive is '@pause SECONDS')");
  const std::string number(directive.substr(word.size()));
  char* end = nullptr;
  const double s = std::strtod(number.c_str(), &end);
  if (end == number.c_str() || std::string_view(end).find_first_not_of(kBlank) != std::string_view::npos ||
      !std::isfinite(s) || s < 0 || s > 3600)
    throw bad("'@pause' wants a number of seconds in 0..3600, not '" + number + "'");
  return s;
}

CommandFile read_command_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error("cannot read command file '" + path + "': it is a directory");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read command file '" + path + "': " + std::strerror(errno));
  CommandFile file;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    auto text = utterance_text(line);
    if (!text) continue;
    if (text->front() == '@') {
      (file.lines.empty() ? file.leading_pause : file.lines.back().pause_after) += pause_seconds(*text, path, line_no);
      continue;
    }
    file.lines.push_back({std::move(*text), 0});
  }
  if (in.bad()) throw std::runtime_error("error while reading command file '" + path + "'");
  return file;
}

}  // namespace

class TextConsole : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "text.console",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Typed commands as utterances: one per line from a file or stdin, and every sentence "
            "received on a ROS 2 std_msgs/String topic.",
        .license = "Apache-2.0",
        .params = {Param::path("file", "",
                               "file of commands, one per line ('#' comments); empty = read stdin"),
                   Param::real("interval", 1.0, "time between two lines read from the file")
                       .range(0, 60)
                       .unit("s"),
                   Param::real("start_delay", 0.5,
                               "time from configure to the first line of the file")
                       .range(0, 60)
                       .unit("s")},
        .topics = {beckon::writes<beckon_msg_Utterance>("utterance", "beckon/utterance",
                                                        beckon::Qos::command,
                                                        "each typed or received sentence"),
                   beckon::reads<std_msgs_msg_dds__String_>(
                       "sentences", "rt/beckon/sentence", beckon::Qos::command,
                       "sentences from other programs (ROS 2 std_msgs/String)")}};
  }

  void on_configure() override {
    utterance_ = publisher<beckon_msg_Utterance>("utterance");
    subscribe<std_msgs_msg_dds__String_>("sentences", [this](const std_msgs_msg_dds__String_& msg) {
      // A sentence is read like a file: one utterance per line.
      std::string_view rest = beckon::str(msg.data_);
      while (!rest.empty()) {
        const std::size_t end = std::min(rest.find('\n'), rest.size());
        if (auto text = utterance_text(rest.substr(0, end))) emit(*text);
        rest.remove_prefix(std::min(end + 1, rest.size()));
      }
    });
    file_ = param<std::string>("file");
    stdin_ended_ = false;
    file_lines_.clear();
    next_line_ = 0;
    if (!file_.empty()) {
      CommandFile file = read_command_file(file_);
      file_lines_ = std::move(file.lines);
      interval_s_ = param<double>("interval");
      // Host timers only, so the replay clock plays the file the same way every run.
      next_ = after(beckon::to_nanoseconds(param<double>("start_delay") + file.leading_pause), [this] { play_next_line(); });
    }
  }

  void on_activate() override {
    active_ = true;
    ++activation_;
    if (file_.empty() && !stdin_ended_) start_stdin_reader();
  }

  void on_deactivate() override { go_inactive(); }
  void on_shutdown() override { go_inactive(); }
  bool on_error() override {
    go_inactive();
    return true;
  }

 private:
  void go_inactive() {
    active_ = false;
    stdin_reader_ = {};  // requests stop and joins (within one poll timeout)
  }

  void play_next_line() {
    double pause = 0;
    if (next_line_ < file_lines_.size()) {
      emit(file_lines_[next_line_].text);
      pause = file_lines_[next_line_++].pause_after;
    }
    if (next_line_ < file_lines_.size())
      next_ = after(beckon::to_nanoseconds(interval_s_ + pause), [this] { play_next_line(); });
    else if (pause > 0)  // a pause after the last line holds the end of input back
      next_ = after(beckon::to_nanoseconds(pause), [this] { input_finished(); });
    else
      input_finished();
  }

  void emit(const std::string& text) {
    log_info("> ", beckon::printable(text));
    beckon::Sample<beckon_msg_Utterance> u;
    beckon::set_stamp(u->header, now_ns(), "");
    beckon::assign(u->text, text);
    u->confidence = 1.0;
    beckon::assign(u->modality, "text");
    beckon::assign(u->source, name());
    if (!utterance_.publish(*u)) log_warn("could not publish an utterance");
  }

  void start_stdin_reader() {
    stdin_reader_ = std::jthread([this, activation = activation_](std::stop_token stop) {
      read_stdin(stop, activation);
    });
  }

  // On its own thread: reads fd 0 without blocking past a stop request, hands lines to the
  // executor. Nothing else of the plugin is touched here.
  void read_stdin(const std::stop_token& stop, std::uint64_t activation) {
    std::string pending;
    std::array<char, 4096> chunk{};
    while (!stop.stop_requested()) {
      pollfd fd{STDIN_FILENO, POLLIN, 0};
      const int ready = ::poll(&fd, 1, kStdinPollMs);
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) continue;
      const ssize_t n = (ready < 0 || (fd.revents & POLLNVAL)) ? -1 : ::read(STDIN_FILENO, chunk.data(), chunk.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {  // end of input, or stdin closed or unreadable: no more lines either way
        const std::string why = n < 0 ? std::string("stdin unreadable: ") + std::strerror(errno) : std::string();
        post([this, activation, last = std::move(pending), why] {
          if (!current(activation)) return;
          if (auto text = utterance_text(last)) emit(*text);
          if (!why.empty()) log_warn(why);
          stdin_ended_ = true;
          input_finished();
        });
        return;
      }
      pending.append(chunk.data(), static_cast<std::size_t>(n));
      std::size_t end = 0;
      while ((end = pending.find('\n')) != std::string::npos) {
        post([this, activation, line = pending.substr(0, end)] {
          if (!current(activation)) return;  // typed just before a deactivate
          if (auto text = utterance_text(line)) emit(*text);
        });
        pending.erase(0, end + 1);
      }
    }
  }

  bool current(std::uint64_t activation) const { return active_ && activation == activation_; }

  beckon::Publisher<beckon_msg_Utterance> utterance_;
  std::string file_;
  std::vector<FileLine> file_lines_;  // utterances of the file, comments and blanks dropped
  std::size_t next_line_ = 0;
  double interval_s_ = 0;
  bool active_ = false;
  bool stdin_ended_ = false;
  std::uint64_t activation_ = 0;  // lines posted by an earlier activation's reader are stale
  std::jthread stdin_reader_;      // last member: stopped and joined before the rest goes
  beckon::Timer next_;  // the next line (or the end), when it is due
};

BECKON_PLUGIN(TextConsole)
