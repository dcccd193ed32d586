#include "beckon/handpose/training.hpp"

#include <algorithm>
#include <chrono>

namespace beckon::handpose {

bool Selection::accepts(const LabelledCloud& c) const {
  if (hand && c.hand != *hand) return false;
  return labels.empty() || std::find(labels.begin(), labels.end(), c.label) != labels.end();
}

Database train(const Dataset& data, const Selection& selection, const TrainOptions& options,
               std::vector<std::string>* skipped) {
  Database db;
  db.extraction = options.extraction;
  db.distance = options.distance;
  for (const LabelledCloud& c : data.clouds) {
    if (!selection.accepts(c)) continue;
    const auto cloud = load_pcd(data.path_of(c));
    const HandCloud hand = extract_hand(cloud, c.arm(), options.extraction);
    if (!hand.found()) {
      if (skipped) skipped->push_back(c.file + ": " + hand.reason);
      continue;
    }
    try {
      db.models.push_back({c.label, c.person, describe(hand.points, options.extraction)});
    } catch (const std::invalid_argument& e) {
      if (skipped) skipped->push_back(c.file + ": " + e.what());
    }
  }
  if (db.models.empty())
    throw DatasetError(data.folder.string() + ": no selected cloud has a hand to train on");
  if (options.reject_factor > 0)
    db.reject_distance =
        spread_threshold(db.models, db.distance, options.reject_quantile, options.reject_factor);
  return db;
}

Recognition recognise(const Classifier& classifier, const geometry::OrganisedCloud& cloud,
                      const ArmJoints& arm, CropMethod crop) {
  Recognition out;
  const ExtractionOptions& options = classifier.database().extraction;
  const HandCloud hand = extract_hand(cloud, arm, options, crop);
  out.points = hand.points.size();
  if (!hand.found()) {
    out.vote.rejected = true;
    out.vote.reason = hand.reason;
    return out;
  }
  try {
    out.vote = classifier.classify(describe(hand.points, options));
  } catch (const std::invalid_argument& e) {
    out.vote.rejected = true;
    out.vote.reason = e.what();
  }
  return out;
}

Evaluation evaluate(const Classifier& classifier, const Dataset& test, const Selection& selection,
                    CropMethod crop, const std::function<void(int, int)>& progress) {
  Evaluation ev;
  const int total = static_cast<int>(std::count_if(
      test.clouds.begin(), test.clouds.end(), [&](const auto& c) { return selection.accepts(c); }));
  for (const LabelledCloud& c : test.clouds) {
    if (!selection.accepts(c)) continue;
    const auto cloud = load_pcd(test.path_of(c));
    const auto started = std::chrono::steady_clock::now();
    const Recognition r = recognise(classifier, cloud, c.arm(), crop);
    ev.frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count());
    ++ev.n;
    auto& pc = ev.per_class[c.label];
    ++pc.second;
    const std::string got = r.vote.rejected ? "rejected" : r.vote.label;
    if (r.vote.rejected) {
      ++ev.rejected;
      if (r.points == 0) ++ev.no_hand;
    } else if (got == c.label) {
      ++ev.correct, ++pc.first;
    }
    ++ev.confusion[{c.label, got}];
    if (progress) progress(ev.n, total);
  }
  return ev;
}

}  // namespace beckon::handpose
