#include "beckon_env.hpp"

#include <regex>
#include <stdexcept>

namespace beckon::itest {

std::string demo_copy(const TempDir& dir, int domain) {
  // Every file of configs/, so includes and the commands file resolve as in the source tree.
  for (const auto& entry : fs::directory_iterator(kDemoConfig.parent_path()))
    if (entry.is_regular_file())
      fs::copy_file(entry.path(), dir / entry.path().filename().string(), fs::copy_options::overwrite_existing);
  std::string text = read_file(kDemoConfig);
  if (text.empty()) throw std::runtime_error("cannot read " + kDemoConfig.string());
  const std::regex domain_line(R"((^|\n)domain:[^\n]*)");
  const std::string replacement = "$1domain: " + std::to_string(domain);
  if (std::regex_search(text, domain_line))
    text = std::regex_replace(text, domain_line, replacement, std::regex_constants::format_first_only);
  else
    text = "domain: " + std::to_string(domain) + "\n" + text;
  return dir.write("demo.yaml", text).string();
}

}  // namespace beckon::itest
