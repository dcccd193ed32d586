// beckon-eval (`beckon eval KIND ...`): the evaluators, one sub-command each, with their own
// options. Each scores real recordings the way the deployment's plugin would see them.
#pragma once

#include <functional>
#include <vector>

#include "beckon/cli/cli.hpp"

namespace beckon::eval {

// An evaluator: its sub-command and what runs when it was given (an exit code).
struct Evaluator {
  CLI::App* app;
  std::function<int()> run;
};

void add_speech(CLI::App& eval, std::vector<Evaluator>& out);    // speech.cpp
void add_gestures(CLI::App& eval, std::vector<Evaluator>& out);  // gestures.cpp
void add_scenario(CLI::App& eval, std::vector<Evaluator>& out);  // scenario.cpp
void add_handpose(CLI::App& eval, std::vector<Evaluator>& out);  // handpose.cpp
void add_pointing(CLI::App& eval, std::vector<Evaluator>& out);  // pointing.cpp

}  // namespace beckon::eval
