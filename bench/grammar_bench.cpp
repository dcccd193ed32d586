// Matching sentences against JSGF grammars (beckon::grammar), on the cases tests/unit's
// GrammarScale checks for correctness: a grammar of 300+ rules and a 30-word sentence, and a
// highly ambiguous grammar (nested repeats) that must stay polynomial. Next to them, a 4-word
// command against the shipped movement grammar: the everyday case, as the baseline of the ratios.
// `build/bench/grammar_bench`.
#include <benchmark/benchmark.h>

#include <sstream>
#include <string>

#include "beckon/grammar/grammar.hpp"

namespace {
namespace grammar = beckon::grammar;

const grammar::Grammar& movement() {
  static const grammar::Grammar g = grammar::Grammar::load(grammar::shipped_grammar_dir() / "movement.gram");
  return g;
}

void BM_EverydayCommand(benchmark::State& state) {
  const grammar::Grammar& g = movement();
  for (auto _ : state) benchmark::DoNotOptimize(g.match("go forward ten meters"));
}

void BM_ThirtyWordsThreeHundredRules(benchmark::State& state) {
  std::ostringstream text;
  text << "#JSGF V1.0;\ngrammar big;\nimport <numbers.number>;\n";
  for (int i = 0; i < 300; ++i) text << "<w" << i << "> = word" << i << " | alt" << i << " [<number>];\n";
  text << "public <s> = (<w0> | <w1> | <w2> | <w3> | <thing>)+ <number> {N(#)} end;\n<thing> = ";
  for (int i = 0; i < 300; ++i) text << (i ? " | " : "") << "<w" << i << ">";
  text << ";\n";
  const grammar::Grammar g = grammar::Grammar::parse(text.str(), "big.gram", grammar::shipped_grammar_dir());
  std::string sentence;
  for (int i = 0; i < 24; ++i) sentence += "word" + std::to_string(i * 11) + " ";
  sentence += "three hundred and twenty one end";
  for (auto _ : state) benchmark::DoNotOptimize(g.match(sentence));
}

void BM_AmbiguousNestedRepeats(benchmark::State& state) {
  const grammar::Grammar g = grammar::Grammar::parse(
      "#JSGF V1.0;\ngrammar test;\npublic <r> = ((a | a a | <pair>)+ [<r>])* end;\n<pair> = a a | <pair> a;", "test.gram");
  std::string sentence;
  for (int i = 0; i < 29; ++i) sentence += "a ";
  const std::string yes = sentence + "end", no = sentence + "a";
  for (auto _ : state) {
    benchmark::DoNotOptimize(g.match(yes));
    benchmark::DoNotOptimize(g.match(no));
  }
}

BENCHMARK(BM_EverydayCommand)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThirtyWordsThreeHundredRules)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmbiguousNestedRepeats)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
