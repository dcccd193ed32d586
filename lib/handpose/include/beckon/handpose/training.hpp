// Training a database from labelled clouds and scoring a classifier on others (`beckon handpose
// train`, `beckon eval handpose`). The same functions serve synthetic and real captures.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "beckon/handpose/classifier.hpp"
#include "beckon/handpose/dataset.hpp"

namespace beckon::handpose {

// Which clouds of a dataset take part: labels (empty = all) and hands (empty = both).
struct Selection {
  std::vector<std::string> labels;
  std::optional<pointing::Side> hand;
  bool accepts(const LabelledCloud& c) const;
};

struct TrainOptions {
  ExtractionOptions extraction;
  Distance distance = Distance::chi_square;
  double reject_quantile = 0.99;  // spread_threshold's quantile and factor; factor 0 = never reject
  double reject_factor = 1.5;
};

// One database from every selected cloud whose hand was found; `skipped` gets the others'
// reasons ("FILE: why").
Database train(const Dataset& data, const Selection& selection, const TrainOptions& options,
               std::vector<std::string>* skipped = nullptr);

struct Evaluation {
  int n = 0;  // clouds classified
  int correct = 0;
  int rejected = 0;  // counted in n, never correct
  int no_hand = 0;   // counted in n and rejected: extraction found no hand
  std::map<std::string, std::pair<int, int>> per_class;          // expected -> (correct, total)
  std::map<std::pair<std::string, std::string>, int> confusion;  // (expected, got or "rejected")
  std::vector<double> frame_ms;  // crop + cluster + VFH + k-NN per cloud (loading not counted)
};

// Classifies every selected cloud of `test`; `progress` (optional) is called after each.
Evaluation evaluate(const Classifier& classifier, const Dataset& test, const Selection& selection,
                    CropMethod crop = CropMethod::scan,
                    const std::function<void(int done, int total)>& progress = {});

// One hand, end to end, as gesture.handpose runs it: extraction, VFH, vote. A missing hand or a
// failed descriptor is a rejected Vote with the reason.
struct Recognition {
  Vote vote;
  std::size_t points = 0;  // in the hand's cluster
};
Recognition recognise(const Classifier& classifier, const geometry::OrganisedCloud& cloud,
                      const ArmJoints& arm, CropMethod crop = CropMethod::scan);

}  // namespace beckon::handpose
