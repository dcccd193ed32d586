#include "beckon/gesture/recognizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace beckon::gesture {
using namespace skeleton;  // frames and joints

Recognizer::Recognizer(TemplateDatabase db, RecognizerOptions options)
    : db_(std::move(db)), options_(options),
      reject_distance_(options.reject_distance < 0 ? db_.reject_distance : options.reject_distance) {
  if (db_.templates.empty()) throw DatabaseError("the gesture database holds no templates");
  index_.assign(db_.templates);
}

Recognition Recognizer::recognize(const std::vector<SkeletonFrame>& frames) const {
  try {
    return recognize(features(frames, db_.features));
  } catch (const std::exception& e) {  // SkeletonFileError, DtwError: the clip is unusable
    Recognition r;
    r.reason = std::string("unusable segment: ") + e.what();
    return r;
  }
}

Recognition Recognizer::recognize(const Sequence& query) const {
  Recognition r;
  if (query.length() == 0) {
    r.reason = "empty segment";
    return r;
  }
  if (query.dims() != db_.templates.front().sequence.dims()) {
    r.reason = "features have " + std::to_string(query.dims()) + " dims, the database " +
               std::to_string(db_.templates.front().sequence.dims());
    return r;
  }
  SearchOptions search;
  search.dtw.band = options_.band;
  search.relevance = options_.relevance;
  // Nothing beyond the rejection distance needs an exact distance, which makes an unknown
  // movement cheap (most of its classes would otherwise fall inside the relevance window of a
  // poor best match); (1 + relevance) keeps every class that can share an accepted best exact.
  if (reject_distance_ > 0) search.max_distance = reject_distance_ * (1 + options_.relevance);
  const SearchResult found = index_.nearest(query, search);
  r.dtw_evaluations = found.dtw_evaluations;
  char text[160];
  if (!std::isfinite(found.distance)) {
    if (reject_distance_ > 0)
      std::snprintf(text, sizeof text, "no template within reject_distance %.3f", reject_distance_);
    else
      std::snprintf(text, sizeof text, "no template can be aligned with the segment (band too narrow for its length)");
    r.reason = text;
    return r;
  }
  r.label = db_.templates[found.best].label;
  r.distance = found.distance;
  // Shares: exp(-sharpness * (d / d_best - 1)) inside the relevance window.
  const double best = std::max(found.distance, 1e-12);
  double total = 0;
  for (std::size_t c = 0; c < found.labels.size(); ++c) {
    const double d = found.class_distance[c];
    const double ratio = d / best;
    const double w = ratio <= 1 + options_.relevance ? std::exp(-options_.sharpness * (ratio - 1)) : 0.0;
    r.distribution.push_back({found.labels[c], w, d});
    total += w;
  }
  for (ClassShare& s : r.distribution) s.probability /= total;
  std::stable_sort(r.distribution.begin(), r.distribution.end(),
                   [](const ClassShare& a, const ClassShare& b) { return a.probability > b.probability; });
  for (const ClassShare& s : r.distribution)
    if (s.label == r.label) r.confidence = s.probability;
  if (reject_distance_ > 0 && found.distance > reject_distance_) {
    std::snprintf(text, sizeof text, "nearest template (%s) at distance %.3f, beyond reject_distance %.3f",
                  r.label.c_str(), found.distance, reject_distance_);
    r.reason = text;
  } else if (r.confidence < options_.min_confidence) {
    std::snprintf(text, sizeof text, "ambiguous: %s has only %.2f of the distribution (min_confidence %.2f)",
                  r.label.c_str(), r.confidence, options_.min_confidence);
    r.reason = text;
  } else {
    r.rejected = false;
  }
  return r;
}

}  // namespace beckon::gesture
