// Seed 004's matching (section 2.5): every trained VFH is a point in a 308-dimensional space;
// the k = 10 nearest to an incoming hand vote for their poses, each weighted by its closeness.
// beckon adds a confidence (the winner's share of the vote) and a rejection when even the
// nearest model is farther than the database's own spread says a known pose can be.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/handpose/extract.hpp"

namespace beckon::handpose {

enum class Distance { l1, chi_square };
enum class Index {
  brute_force,  // every model, exactly
  kdtree,       // FLANN's randomised k-d trees (PCL's nearest-neighbour library): approximate
};
const char* to_string(Distance d);  // "l1", "chi_square"
const char* to_string(Index i);     // "brute_force", "kdtree"
std::optional<Distance> parse_distance(std::string_view text);
std::optional<Index> parse_index(std::string_view text);
double distance(Distance d, const Descriptor& a, const Descriptor& b);

struct Model {
  std::string label;   // the pose
  std::string person;  // who showed it (train on some people, test on others)
  Descriptor vfh;      // the descriptor the database's extraction names (VFH or ESF)
};

// A trained set of models and how they were extracted (a classifier must describe incoming
// hands the same way). Saved as JSON: {"format":"beckon-handpose","version":1,...}.
struct Database {
  ExtractionOptions extraction;
  Distance distance = Distance::chi_square;
  double reject_distance = 0;  // > 0: rejected when the nearest model is farther
  std::vector<Model> models;

  std::vector<std::string> labels() const;  // sorted, each once
  void save(const std::filesystem::path& file) const;
  static Database load(const std::filesystem::path& file);  // DatabaseError naming the file
};

class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A rejection threshold from the database itself: `factor` times the given quantile of every
// model's distance to its nearest model of another person (what a new person's hand is likely
// to be from the nearest known one).
double spread_threshold(const std::vector<Model>& models, Distance d, double quantile = 0.99,
                        double factor = 1.5);

struct Vote {
  std::string label;  // empty when rejected
  double confidence = 0;
  bool rejected = false;
  std::string reason;
  double nearest = -1;                                       // distance to the nearest model
  std::vector<std::pair<std::string, double>> distribution;  // label, share; best first
};

struct ClassifierOptions {
  int k = 10;  // seed 004
  Index index = Index::brute_force;
  int kdtree_trees = 4;     // FLANN's randomised trees
  int kdtree_checks = 256;  // leaves FLANN visits per query: more is closer to exact
};

class Classifier {
 public:
  explicit Classifier(Database database, ClassifierOptions options = {});
  ~Classifier();
  Classifier(Classifier&&) noexcept;
  Classifier& operator=(Classifier&&) noexcept;

  Vote classify(const Descriptor& query) const;
  const Database& database() const { return database_; }
  const ClassifierOptions& options() const { return options_; }

 private:
  struct FlannIndex;  // FLANN stays in the source
  Database database_;
  ClassifierOptions options_;
  std::size_t dims_ = 0;
  std::unique_ptr<FlannIndex> flann_;
};

}  // namespace beckon::handpose
