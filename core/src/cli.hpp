// Shared pieces of the `beckon` command line.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace beckon::cli {

struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;
  std::vector<std::string> errors;

  bool has(const std::string& name) const {
    return std::any_of(options.begin(), options.end(), [&](const auto& o) { return o.first == name; });
  }
  std::optional<std::string> value(const std::string& name) const {
    std::optional<std::string> v;
    for (const auto& o : options)
      if (o.first == name) v = o.second;  // the last one wins
    return v;
  }
  std::vector<std::string> all(const std::string& name) const {
    std::vector<std::string> out;
    for (const auto& o : options)
      if (o.first == name) out.push_back(o.second);
    return out;
  }
};

Args parse_args(int argc, char** argv, int first, const std::vector<std::string>& valued);
std::optional<double> parse_number(const std::string& text, const std::string& what);

int cmd_topics(const Args& args);
int cmd_echo(const Args& args);
int cmd_pub(const Args& args);
int cmd_record(const Args& args);

}  // namespace beckon::cli
