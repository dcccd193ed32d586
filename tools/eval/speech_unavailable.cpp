// `beckon eval speech` in a build without pocketsphinx (BECKON_WITH_POCKETSPHINX=OFF).
#include <iostream>

#include "eval.hpp"

namespace beckon::eval {

void add_speech(CLI::App& eval, std::vector<Evaluator>& out) {
  CLI::App* cmd = cli::subcommand(eval, "speech", "...", "Not in this build: beckon was built without pocketsphinx.");
  cmd->allow_extras();
  out.push_back({cmd, [] {
                   std::cerr << "beckon eval speech: this beckon was built without pocketsphinx "
                                "(BECKON_WITH_POCKETSPHINX=OFF)\n";
                   return cli::kBadInput;
                 }});
}

}  // namespace beckon::eval
