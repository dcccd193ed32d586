#include "beckon/handpose/classifier.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <flann/flann.hpp>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <variant>

namespace beckon::handpose {

const char* to_string(Distance d) { return d == Distance::l1 ? "l1" : "chi_square"; }
const char* to_string(Index i) { return i == Index::brute_force ? "brute_force" : "kdtree"; }
std::optional<Distance> parse_distance(std::string_view text) {
  if (text == "l1") return Distance::l1;
  if (text == "chi_square") return Distance::chi_square;
  return std::nullopt;
}
std::optional<Index> parse_index(std::string_view text) {
  if (text == "brute_force") return Index::brute_force;
  if (text == "kdtree") return Index::kdtree;
  return std::nullopt;
}

double distance(Distance d, const Descriptor& a, const Descriptor& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("descriptors of " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " bins");
  double sum = 0;
  if (d == Distance::l1) {
    for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(double(a[i]) - b[i]);
  } else {
    // FLANN's chi-square: (a - b)^2 / (a + b), bins empty in both contribute nothing.
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double s = double(a[i]) + b[i];
      if (s > 0) sum += (double(a[i]) - b[i]) * (double(a[i]) - b[i]) / s;
    }
  }
  return sum;
}

std::vector<std::string> Database::labels() const {
  std::vector<std::string> out;
  for (const Model& m : models) out.push_back(m.label);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void Database::save(const std::filesystem::path& file) const {
  nlohmann::json models_json = nlohmann::json::array();
  for (const Model& m : models) {
    // Five significant digits: the k-NN never tells the difference, and the file is half the size.
    nlohmann::json bins = nlohmann::json::array();
    for (const float v : m.vfh) {
      char text[32];
      std::snprintf(text, sizeof text, "%.5g", static_cast<double>(v));
      bins.push_back(std::strtod(text, nullptr));
    }
    models_json.push_back({{"label", m.label}, {"person", m.person}, {"vfh", std::move(bins)}});
  }
  const nlohmann::json doc = {{"format", "beckon-handpose"},
                              {"version", 1},
                              {"extraction",
                               {{"crop_radius_m", extraction.crop_radius_m},
                                {"cluster_tolerance_m", extraction.cluster_tolerance_m},
                                {"min_cluster_points", extraction.min_cluster_points},
                                {"max_cluster_points", extraction.max_cluster_points},
                                {"voxel_m", extraction.voxel_m},
                                {"outlier_neighbours", extraction.outlier_neighbours},
                                {"outlier_stddev", extraction.outlier_stddev},
                                {"normal_radius_m", extraction.normal_radius_m},
                                {"wrist_cut", extraction.wrist_cut},
                                {"depth_scale", extraction.depth_scale},
                                {"descriptor", to_string(extraction.descriptor)}}},
                              {"distance", to_string(distance)},
                              {"reject_distance", reject_distance},
                              {"models", models_json}};
  std::ofstream out(file);
  out << doc.dump() << '\n';
  if (!out) throw DatabaseError(file.string() + ": cannot write");
}

Database Database::load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw DatabaseError(file.string() + ": cannot open");
  const auto fail = [&](const std::string& what) -> DatabaseError {
    return DatabaseError(file.string() + ": " + what);
  };
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw fail(std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object() || doc.value("format", "") != "beckon-handpose")
    throw fail("not a beckon hand-pose database (\"format\": \"beckon-handpose\")");
  if (doc.value("version", 0) != 1)
    throw fail("version " + doc.value("version", nlohmann::json()).dump() +
               ", this beckon reads 1");
  Database db;
  try {
    const auto& e = doc.at("extraction");
    db.extraction.crop_radius_m = e.at("crop_radius_m").get<double>();
    db.extraction.cluster_tolerance_m = e.at("cluster_tolerance_m").get<double>();
    db.extraction.min_cluster_points = e.at("min_cluster_points").get<std::size_t>();
    db.extraction.max_cluster_points = e.at("max_cluster_points").get<std::size_t>();
    db.extraction.voxel_m = e.at("voxel_m").get<double>();
    db.extraction.outlier_neighbours = e.at("outlier_neighbours").get<int>();
    db.extraction.outlier_stddev = e.at("outlier_stddev").get<double>();
    db.extraction.normal_radius_m = e.at("normal_radius_m").get<double>();
    db.extraction.wrist_cut = e.value("wrist_cut", false);
    db.extraction.depth_scale = e.value("depth_scale", 1.0);
    if (!(db.extraction.depth_scale >= 0 && db.extraction.depth_scale <= 1))
      throw fail("extraction.depth_scale " + e.at("depth_scale").dump() + ": from 0 to 1");
    const auto kind = parse_descriptor(e.value("descriptor", "vfh"));
    if (!kind) throw fail("extraction.descriptor " + e.at("descriptor").dump() + ": vfh or esf");
    db.extraction.descriptor = *kind;
    const std::size_t bins = *kind == DescriptorKind::vfh ? kVfhBins : kEsfBins;
    const auto d = parse_distance(doc.at("distance").get<std::string>());
    if (!d) throw fail("distance " + doc.at("distance").dump() + ": l1 or chi_square");
    db.distance = *d;
    db.reject_distance = doc.at("reject_distance").get<double>();
    const auto& models = doc.at("models");
    for (std::size_t i = 0; i < models.size(); ++i) {
      const auto& m = models[i];
      const auto& h = m.at("vfh");
      if (!h.is_array() || h.size() != bins)
        throw fail("model " + std::to_string(i) + ": descriptor has " + std::to_string(h.size()) +
                   " bins, not " + std::to_string(bins));
      Model model{m.at("label").get<std::string>(), m.value("person", ""), Descriptor(bins)};
      for (std::size_t b = 0; b < bins; ++b) {
        model.vfh[b] = h[b].get<float>();
        if (!std::isfinite(model.vfh[b]) || model.vfh[b] < 0)
          throw fail("model " + std::to_string(i) + ": bin " + std::to_string(b) +
                     " is not a finite count");
      }
      db.models.push_back(std::move(model));
    }
  } catch (const nlohmann::json::exception& e) {
    throw fail(e.what());
  }
  if (db.models.empty()) throw fail("no models");
  return db;
}

double spread_threshold(const std::vector<Model>& models, Distance d, double quantile,
                        double factor) {
  std::vector<double> nearest;
  for (std::size_t i = 0; i < models.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < models.size(); ++j)
      if (models[j].person != models[i].person || models[i].person.empty())
        if (j != i) best = std::min(best, distance(d, models[i].vfh, models[j].vfh));
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return 0;
  std::sort(nearest.begin(), nearest.end());
  const auto at = static_cast<std::size_t>(std::clamp(quantile, 0.0, 1.0) * (nearest.size() - 1));
  return factor * nearest[at];
}

struct Classifier::FlannIndex {
  std::vector<float> rows;  // the descriptors, row by row: FLANN keeps a pointer to them
  flann::Matrix<float> data;
  std::variant<std::unique_ptr<flann::Index<flann::L1<float>>>,
               std::unique_ptr<flann::Index<flann::ChiSquareDistance<float>>>>
      index;
};

Classifier::Classifier(Database database, ClassifierOptions options)
    : database_(std::move(database)), options_(options) {
  if (database_.models.empty()) throw std::invalid_argument("classifier: no models");
  if (options_.k < 1) throw std::invalid_argument("classifier: k must be at least 1");
  dims_ = database_.models.front().vfh.size();
  for (const Model& m : database_.models)
    if (m.vfh.size() != dims_)
      throw std::invalid_argument("classifier: models of " + std::to_string(dims_) + " and " +
                                  std::to_string(m.vfh.size()) + " bins");
  if (options_.index == Index::kdtree) {
    flann_ = std::make_unique<FlannIndex>();
    flann_->rows.reserve(database_.models.size() * dims_);
    for (const Model& m : database_.models)
      flann_->rows.insert(flann_->rows.end(), m.vfh.begin(), m.vfh.end());
    flann_->data = flann::Matrix<float>(flann_->rows.data(), database_.models.size(), dims_);
    const flann::KDTreeIndexParams params(options_.kdtree_trees);
    if (database_.distance == Distance::l1) {
      auto index = std::make_unique<flann::Index<flann::L1<float>>>(flann_->data, params);
      index->buildIndex();
      flann_->index = std::move(index);
    } else {
      auto index =
          std::make_unique<flann::Index<flann::ChiSquareDistance<float>>>(flann_->data, params);
      index->buildIndex();
      flann_->index = std::move(index);
    }
  }
}

Classifier::~Classifier() = default;
Classifier::Classifier(Classifier&&) noexcept = default;
Classifier& Classifier::operator=(Classifier&&) noexcept = default;

Vote Classifier::classify(const Descriptor& query) const {
  Vote vote;
  if (query.size() != dims_) {
    vote.rejected = true;
    vote.reason = "the descriptor has " + std::to_string(query.size()) + " bins, the models " +
                  std::to_string(dims_);
    return vote;
  }
  for (const float v : query)
    if (!std::isfinite(v)) {
      vote.rejected = true;
      vote.reason = "the descriptor has a non-finite bin";
      return vote;
    }
  const std::size_t k = std::min<std::size_t>(options_.k, database_.models.size());
  std::vector<std::pair<double, std::size_t>> neighbours;  // distance, model
  if (!flann_) {
    neighbours.reserve(database_.models.size());
    for (std::size_t i = 0; i < database_.models.size(); ++i)
      neighbours.emplace_back(distance(database_.distance, query, database_.models[i].vfh), i);
    std::partial_sort(neighbours.begin(), neighbours.begin() + static_cast<std::ptrdiff_t>(k),
                      neighbours.end());
    neighbours.resize(k);
  } else {
    Descriptor q = query;
    const flann::Matrix<float> query_matrix(q.data(), 1, dims_);
    std::vector<std::vector<std::size_t>> indices;
    std::vector<std::vector<float>> distances;
    const flann::SearchParams params(options_.kdtree_checks);
    std::visit(
        [&](const auto& index) { index->knnSearch(query_matrix, indices, distances, k, params); },
        flann_->index);
    // FLANN reports its own distance forms (L1 exact; chi-square exact); recompute in ours.
    for (const std::size_t i : indices.at(0))
      neighbours.emplace_back(distance(database_.distance, query, database_.models[i].vfh), i);
    std::sort(neighbours.begin(), neighbours.end());
  }
  vote.nearest = neighbours.front().first;
  // Closeness weights: the nearest count most; a zero distance (the very model) must not divide
  // by zero, so every weight has the same small floor.
  const double floor = 1e-6 + 1e-3 * vote.nearest;
  std::map<std::string, double> weight;
  double total = 0;
  for (const auto& [d, i] : neighbours) {
    const double w = 1.0 / (d + floor);
    weight[database_.models[i].label] += w;
    total += w;
  }
  for (const auto& [label, w] : weight) vote.distribution.emplace_back(label, w / total);
  std::sort(vote.distribution.begin(), vote.distribution.end(), [](const auto& a, const auto& b) {
    return a.second > b.second || (a.second == b.second && a.first < b.first);
  });
  if (database_.reject_distance > 0 && vote.nearest > database_.reject_distance) {
    vote.rejected = true;
    vote.reason = "the nearest model is " + std::to_string(vote.nearest) + " away (limit " +
                  std::to_string(database_.reject_distance) + ")";
    return vote;
  }
  vote.label = vote.distribution.front().first;
  vote.confidence = vote.distribution.front().second;
  return vote;
}

}  // namespace beckon::handpose
