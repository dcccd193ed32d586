// The evaluators a build leaves out (its optional libraries OFF) still answer, and say why.
#include <iostream>
#include <string>

#include "eval.hpp"

namespace beckon::eval {
namespace {

[[maybe_unused]] void add_unavailable(CLI::App& eval, std::vector<Evaluator>& out, const std::string& kind, const std::string& missing) {
  CLI::App* cmd = cli::subcommand(eval, kind, "...", "Not in this build: beckon was built without " + missing + ".");
  cmd->allow_extras();
  out.push_back({cmd, [kind, missing] {
                   std::cerr << "beckon eval " << kind << ": this beckon was built without " << missing << "\n";
                   return cli::kBadInput;
                 }});
}

}  // namespace

#if !BECKON_EVAL_SPEECH
void add_speech(CLI::App& eval, std::vector<Evaluator>& out) {
  add_unavailable(eval, out, "speech", "pocketsphinx and libsndfile (BECKON_WITH_POCKETSPHINX, BECKON_WITH_SNDFILE)");
}
#endif
#if !BECKON_EVAL_HANDPOSE
void add_handpose(CLI::App& eval, std::vector<Evaluator>& out) {
  add_unavailable(eval, out, "handpose", "PCL (BECKON_WITH_PCL)");
}
#endif
#if !BECKON_EVAL_SCENARIO
void add_scenario(CLI::App& eval, std::vector<Evaluator>& out) {
  add_unavailable(eval, out, "scenario", "libsndfile (BECKON_WITH_SNDFILE)");
}
#endif

}  // namespace beckon::eval
