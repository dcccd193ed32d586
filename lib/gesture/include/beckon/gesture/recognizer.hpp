// From a segmented clip to a decision: features as the database says, the exact nearest-template
// search, and a distribution over every class for the fusion policy.
#pragma once

#include <string>
#include <vector>

#include "beckon/gesture/database.hpp"
#include "beckon/gesture/dtw.hpp"
#include "beckon/skeleton/msr_action3d.hpp"

namespace beckon::gesture {

struct RecognizerOptions {
  int band = -1;                // Sakoe-Chiba half-width in frames, -1 = none
  double reject_distance = -1;  // < 0: the database's; 0: never reject by distance
  double min_confidence = 0.3;  // best class share below it = rejected as ambiguous
  // Distribution: share of class c proportional to exp(-sharpness * (d_c / d_best - 1)) for the
  // classes within (1 + relevance) of the best distance, 0 for the others (their share would be
  // below exp(-sharpness * relevance) = 8 % of the best's at the defaults).
  double sharpness = 10;
  double relevance = 0.25;
};

struct ClassShare {
  std::string label;
  double probability = 0;
  double distance = kInfinity;  // nearest template of the class (a lower bound beyond the window)
};

struct Recognition {
  std::string label;  // best class, even when rejected (for logs); empty if nothing was compared
  double confidence = 0;
  double distance = kInfinity;
  bool rejected = true;
  std::string reason;                    // why rejected
  std::vector<ClassShare> distribution;  // every class of the database, most likely first
  std::size_t dtw_evaluations = 0;
};

class Recognizer {
 public:
  Recognizer(TemplateDatabase db, RecognizerOptions options);
  // Never throws for bad clips: an unusable clip (empty, no shoulders) is a rejection.
  Recognition recognize(const std::vector<skeleton::SkeletonFrame>& frames) const;
  Recognition recognize(const Sequence& features) const;
  const TemplateDatabase& database() const { return db_; }
  double reject_distance() const { return reject_distance_; }

 private:
  TemplateDatabase db_;
  RecognizerOptions options_;
  double reject_distance_ = 0;
  TemplateIndex index_;  // prepared once: the search's per-class bounds and template data
};

}  // namespace beckon::gesture
