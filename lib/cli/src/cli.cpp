#include "beckon/cli/cli.hpp"

#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace beckon::cli {
namespace {

// What each sub-command does, as given to subcommand(): its description starts with the usage
// (which may take several lines), so the parent's list takes the summary from here.
std::map<const CLI::App*, std::string>& summaries() {
  static std::map<const CLI::App*, std::string> by_command;
  return by_command;
}

// The first sentence of a text (up to ". ", ":" at a line's end, or the end), its lines joined,
// cut at a word before 80 characters.
std::string first_sentence(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool last = i + 1 == text.size() || text[i + 1] == ' ' || text[i + 1] == '\n';
    if (c == '\n') {
      if (!out.empty() && out.back() == ':') break;
      out += ' ';
      continue;
    }
    out += c;
    if (c == '.' && last) break;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ':')) out.pop_back();
  constexpr std::size_t kWidth = 80;
  if (out.size() > kWidth) {
    const std::size_t cut = out.rfind(' ', kWidth - 4);
    out = out.substr(0, cut == std::string::npos ? kWidth - 4 : cut) + " ...";
  }
  return out;
}

// CLI11's help, with the usage line written by the command itself (the first line of its
// description) instead of CLI11's generic "Usage: NAME [OPTIONS]".
class Formatter : public CLI::Formatter {
 public:
  Formatter() { label("OPTIONS", "options"); }
  std::string make_usage(const CLI::App*, std::string) const override { return {}; }
  // A sub-command in its parent's list: its name and the first sentence of what it does, on one
  // line.
  std::string make_subcommand(const CLI::App* sub) const override {
    const auto summary = summaries().find(sub);
    const std::string text = first_sentence(summary != summaries().end() ? summary->second : sub->get_description());
    std::ostringstream out;
    CLI::detail::format_help(out, sub->get_display_name(true), text, column_width_);
    return out.str();
  }
};

std::optional<double> finite_number(const std::string& text) {
  double value = 0;
  if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void set_up(CLI::App& app, const std::string& name, const std::string& usage, const std::string& summary) {
  app.description("usage: " + name + (usage.empty() ? "" : " " + usage) + (summary.empty() ? "" : "\n" + summary));
  app.formatter(std::make_shared<Formatter>());
  app.set_help_flag("-h,--help", "print this help and exit");
  app.option_defaults()->always_capture_default();
  app.get_formatter()->column_width(28);
}

}  // namespace

const CLI::Validator kFinite(
    [](const std::string& text) { return finite_number(text) ? std::string() : "expects a finite number, got '" + text + "'"; },
    "");

CLI::Validator at_least(double minimum) {
  return CLI::Validator(
      [minimum](const std::string& text) {
        const std::optional<double> v = finite_number(text);
        if (!v) return "expects a finite number, got '" + text + "'";
        return *v >= minimum ? std::string() : "must be at least " + number_text(minimum) + ", got " + text;
      },
      "");
}

CLI::Validator between(double minimum, double maximum) {
  return CLI::Validator(
      [minimum, maximum](const std::string& text) {
        const std::optional<double> v = finite_number(text);
        if (!v) return "expects a finite number, got '" + text + "'";
        if (*v >= minimum && *v <= maximum) return std::string();
        return "must be between " + number_text(minimum) + " and " + number_text(maximum) + ", got " + text;
      },
      "");
}

Command::Command(const std::string& name, const std::string& usage, const std::string& summary)
    : CLI::App(summary, name) {
  set_up(*this, name, usage, summary);
}

CLI::App* subcommand(CLI::App& parent, const std::string& word, const std::string& usage, const std::string& summary) {
  CLI::App* sub = parent.add_subcommand(word, summary);
  set_up(*sub, full_name(parent) + " " + word, usage, summary);
  summaries()[sub] = summary;
  return sub;
}

std::string full_name(const CLI::App& app) {
  std::string name = app.get_name();
  for (const CLI::App* p = app.get_parent(); p; p = p->get_parent()) name = p->get_name() + " " + name;
  return name;
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    // The help of the sub-command that was asked for, not of the whole program.
    const CLI::App* asked = &app;
    for (auto subs = app.get_subcommands(); !subs.empty(); subs = subs.front()->get_subcommands()) asked = subs.front();
    std::cout << asked->help();
    return kOk;
  } catch (const CLI::ParseError& e) {
    const CLI::App* failed = &app;
    for (auto subs = app.get_subcommands(); !subs.empty(); subs = subs.front()->get_subcommands()) failed = subs.front();
    const std::string name = full_name(*failed);
    // A word where a sub-command belongs is an unknown command, not a missing one.
    const std::vector<std::string> rest = failed->remaining();
    if (dynamic_cast<const CLI::RequiredError*>(&e) && failed->get_require_subcommand_min() > 0 && !rest.empty() &&
        failed->get_subcommands().empty())
      std::cerr << name << ": unknown command '" << rest.front() << "' (see " << name << " --help)\n";
    else
      std::cerr << name << ": " << e.what() << " (see " << name << " --help)\n";
    return kBadInput;
  }
  return std::nullopt;
}

}  // namespace beckon::cli
