// The gesture template database: a versioned JSON file (docs in this folder's README) holding
// the feature settings the templates were made with, the rejection threshold, and every
// template's label, origin and feature frames. Written by `beckon gesture train`, read by
// gesture.dtw.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/gesture/dtw.hpp"
#include "beckon/gesture/features.hpp"

namespace beckon::gesture {

inline constexpr const char* kDatabaseFormat = "beckon-gesture-templates";
inline constexpr int kDatabaseVersion = 1;

class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TemplateInfo {
  std::string source;  // where it came from (a clip file, a recording and time)
  int subject = 0;     // 0 = unknown
};

struct TemplateDatabase {
  FeatureOptions features;        // queries must be made the same way
  double reject_distance = 0;     // nearest distance above it = rejected; 0 = never
  std::vector<Template> templates;
  std::vector<TemplateInfo> info;  // same order as templates
  std::string created_by;          // free text: command line, date
};

// Writes to a temporary file and renames it over path, so a crash never leaves half a database.
void save_database(const TemplateDatabase& db, const std::filesystem::path& path);
// Throws DatabaseError naming the file and what is wrong (format, version, field, template).
TemplateDatabase load_database(const std::filesystem::path& path);

// FeatureOptions <-> the database's "features" object.
std::string feature_set_name(FeatureSet set);
std::string joint_name(skeleton::MsrJoint joint);
FeatureSet parse_feature_set(const std::string& name);  // throws std::invalid_argument
skeleton::MsrJoint parse_origin(const std::string& name);          // throws std::invalid_argument

// The threshold train writes: every template's distance to its nearest other template of the
// same class (leave-one-out), the given quantile of those, times margin. 0 with too few templates.
double suggested_reject_distance(const std::vector<Template>& templates, const DtwOptions& dtw,
                                 double quantile = 0.95, double margin = 1.25);
// The same for a new person: with every template's subject known (none 0, at least two), the
// nearest template of the same class is sought among the *other* subjects' only, as a new person
// is compared with templates of people who are not them.
double suggested_reject_distance(const std::vector<Template>& templates, const std::vector<int>& subjects,
                                 const DtwOptions& dtw, double quantile = 0.95, double margin = 1.25);

}  // namespace beckon::gesture
