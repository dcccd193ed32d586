#include "beckon/gesture/database.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "beckon/files/files.hpp"
#include "beckon/json.hpp"

namespace beckon::gesture {
using namespace skeleton;  // frames and joints

namespace fs = std::filesystem;

namespace {
constexpr std::pair<FeatureSet, const char*> kSets[] = {
    {FeatureSet::hands, "hands"}, {FeatureSet::hands_elbows, "hands-elbows"}, {FeatureSet::arms, "arms"},
    {FeatureSet::body, "body"}};
constexpr std::pair<MsrJoint, const char*> kOrigins[] = {
    {spine, "spine"}, {shoulder_center, "shoulder-centre"}, {hip_center, "hip-centre"}, {head, "head"}};

// Shortest text that reads back as the same float, so a saved database loads bit-identically.
void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
}  // namespace

std::string feature_set_name(FeatureSet set) {
  for (const auto& [s, name] : kSets)
    if (s == set) return name;
  return "?";
}

std::string joint_name(MsrJoint joint) {
  for (const auto& [j, name] : kOrigins)
    if (j == joint) return name;
  return "?";
}

FeatureSet parse_feature_set(const std::string& name) {
  for (const auto& [s, n] : kSets)
    if (name == n) return s;
  throw std::invalid_argument("feature set must be hands, hands-elbows, arms or body, not '" + name + "'");
}

MsrJoint parse_origin(const std::string& name) {
  for (const auto& [j, n] : kOrigins)
    if (name == n) return j;
  throw std::invalid_argument("origin must be spine, shoulder-centre, hip-centre or head, not '" + name + "'");
}

void save_database(const TemplateDatabase& db, const fs::path& path) {
  Json features = Json::object();
  features["set"] = Json(feature_set_name(db.features.set));
  features["origin"] = Json(joint_name(db.features.origin));
  features["follow_origin"] = Json(db.features.follow_origin);
  features["leg_weight"] = Json(static_cast<double>(db.features.leg_weight));
  features["min_confidence"] = Json(static_cast<double>(db.features.min_confidence));
  features["velocity_weight"] = Json(static_cast<double>(db.features.velocity_weight));
  features["center"] = Json(db.features.center);
  // Header through Json; the frames are written by hand, as shortest floats, one template per
  // line, so the file stays small and diff-able.
  std::string out = "{\"format\":";
  out += json::dump(Json(kDatabaseFormat));
  out += ",\"version\":" + std::to_string(kDatabaseVersion);
  out += ",\"created_by\":" + json::dump(Json(db.created_by));
  out += ",\"features\":" + json::dump(features);
  out += ",\"reject_distance\":" + json::dump(Json(db.reject_distance));
  out += ",\"templates\":[\n";
  for (std::size_t t = 0; t < db.templates.size(); ++t) {
    const Template& tp = db.templates[t];
    const TemplateInfo info = t < db.info.size() ? db.info[t] : TemplateInfo{};
    out += "{\"label\":" + json::dump(Json(tp.label)) + ",\"source\":" + json::dump(Json(info.source)) +
           ",\"subject\":" + std::to_string(info.subject) + ",\"dims\":" + std::to_string(tp.sequence.dims()) +
           ",\"frames\":" + std::to_string(tp.sequence.length()) + ",\"values\":[";
    const auto& v = tp.sequence.values();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out += ',';
      append_float(out, v[i]);
    }
    out += t + 1 < db.templates.size() ? "]},\n" : "]}\n";
  }
  out += "]}\n";

  try {
    files::write_atomically(path, out);
  } catch (const files::FileError& e) {
    throw DatabaseError(e.what());
  }
}

TemplateDatabase load_database(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw DatabaseError(path.string() + ": cannot read the gesture database");
  std::stringstream buffer;
  buffer << f.rdbuf();
  const std::string where = path.string() + ": ";
  Json doc;
  try {
    doc = json::parse(buffer.str());
  } catch (const JsonError& e) {
    throw DatabaseError(where + "not a gesture database (JSON: " + e.what() + ")");
  }
  try {
    const Json* format = json::find(doc, "format");
    if (!format || !format->is_string() || json::to_string(*format) != kDatabaseFormat)
      throw DatabaseError(where + "not a gesture database (\"format\" must be \"" + kDatabaseFormat + "\")");
    const std::int64_t version = json::to_int(json::at(doc, "version"));
    if (version != kDatabaseVersion)
      throw DatabaseError(where + "database version " + std::to_string(version) + "; this beckon reads version " +
                          std::to_string(kDatabaseVersion) + " (train it again)");
    TemplateDatabase db;
    if (const Json* c = json::find(doc, "created_by"); c && c->is_string()) db.created_by = json::to_string(*c);
    const Json& features = json::at(doc, "features");
    db.features.set = parse_feature_set(json::to_string(json::at(features, "set")));
    db.features.origin = parse_origin(json::to_string(json::at(features, "origin")));
    db.features.follow_origin = json::to_bool(json::at(features, "follow_origin"));
    db.features.leg_weight = static_cast<float>(json::to_double(json::at(features, "leg_weight")));
    db.features.min_confidence = static_cast<float>(json::to_double(json::at(features, "min_confidence")));
    db.features.velocity_weight = static_cast<float>(json::to_double(json::at(features, "velocity_weight")));
    db.features.center = json::to_bool(json::at(features, "center"));
    db.reject_distance = json::to_double(json::at(doc, "reject_distance"));
    if (!(db.reject_distance >= 0) || !std::isfinite(db.reject_distance))
      throw DatabaseError(where + "reject_distance must be a finite number >= 0");
    std::size_t index = 0;
    std::size_t dims = 0;
    for (const Json& t : json::to_array(json::at(doc, "templates"))) {
      const std::string at = where + "template " + std::to_string(index++) + ": ";
      const std::string label = json::to_string(json::at(t, "label"));
      if (label.empty()) throw DatabaseError(at + "empty label");
      const auto d = static_cast<std::size_t>(json::to_int(json::at(t, "dims")));
      const auto frames = static_cast<std::size_t>(json::to_int(json::at(t, "frames")));
      const Json::array_t& values = json::to_array(json::at(t, "values"));
      if (d == 0 || frames == 0 || values.size() != d * frames)
        throw DatabaseError(at + "has " + std::to_string(values.size()) + " values, not dims x frames = " +
                            std::to_string(d) + " x " + std::to_string(frames));
      if (dims != 0 && d != dims)
        throw DatabaseError(at + std::to_string(d) + " dims where the others have " + std::to_string(dims));
      dims = d;
      std::vector<float> v;
      v.reserve(values.size());
      for (const Json& x : values) v.push_back(static_cast<float>(json::to_double(x)));
      try {
        db.templates.push_back({label, Sequence(d, std::move(v))});
      } catch (const DtwError& e) {
        throw DatabaseError(at + e.what());
      }
      TemplateInfo info;
      if (const Json* s = json::find(t, "source"); s && s->is_string()) info.source = json::to_string(*s);
      if (const Json* s = json::find(t, "subject"); s && s->is_number_integer()) info.subject = static_cast<int>(json::to_int(*s));
      db.info.push_back(std::move(info));
    }
    if (db.templates.empty()) throw DatabaseError(where + "holds no templates");
    return db;
  } catch (const JsonError& e) {
    throw DatabaseError(where + e.what());
  } catch (const std::invalid_argument& e) {
    throw DatabaseError(where + e.what());
  }
}

double suggested_reject_distance(const std::vector<Template>& templates, const DtwOptions& dtw_options,
                                 double quantile, double margin) {
  return suggested_reject_distance(templates, {}, dtw_options, quantile, margin);
}

double suggested_reject_distance(const std::vector<Template>& templates, const std::vector<int>& subjects,
                                 const DtwOptions& dtw_options, double quantile, double margin) {
  const bool by_subject = subjects.size() == templates.size() &&
                          std::any_of(subjects.begin(), subjects.end(), [&](int s) { return s != subjects.front(); }) &&
                          std::none_of(subjects.begin(), subjects.end(), [](int s) { return s == 0; });
  std::vector<double> nearest_same;
  for (std::size_t i = 0; i < templates.size(); ++i) {
    double best = kInfinity;
    for (std::size_t j = 0; j < templates.size(); ++j)
      if (j != i && templates[j].label == templates[i].label && (!by_subject || subjects[j] != subjects[i]))
        best = std::min(best, dtw_bounded(templates[i].sequence, templates[j].sequence, dtw_options, best));
    if (std::isfinite(best)) nearest_same.push_back(best);
  }
  if (nearest_same.size() < 2) return 0;
  std::sort(nearest_same.begin(), nearest_same.end());
  const auto k = static_cast<std::size_t>(std::ceil(quantile * static_cast<double>(nearest_same.size() - 1)));
  return nearest_same[std::min(k, nearest_same.size() - 1)] * margin;
}

}  // namespace beckon::gesture
