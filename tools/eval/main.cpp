// beckon-eval: `beckon eval speech|gestures|scenario|handpose|pointing ...`.
#include <iostream>

#include "eval.hpp"

int main(int argc, char** argv) {
  using namespace beckon;
  cli::Command app("beckon eval", "(speech | gestures | scenario | handpose | pointing) [options]",
                   "Scores recognisers and whole deployments on recordings (see each KIND's --help).\n"
                   "Exit codes: 0 done, 1 a scenario failed, 2 bad input.");
  app.require_subcommand(1);
  std::vector<eval::Evaluator> evaluators;
  eval::add_speech(app, evaluators);
  eval::add_gestures(app, evaluators);
  eval::add_scenario(app, evaluators);
  eval::add_handpose(app, evaluators);
  eval::add_pointing(app, evaluators);
  if (const auto done = cli::parse(app, argc, argv)) return *done;
  for (const eval::Evaluator& e : evaluators)
    if (e.app->parsed()) return e.run();
  return cli::kBadInput;
}
