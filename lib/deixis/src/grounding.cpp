#include "beckon/deixis/grounding.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <set>

namespace beckon::deixis {

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::object:
      return "object";
    case Outcome::place:
      return "place";
    case Outcome::ask:
      return "ask";
    case Outcome::none:
      return "none";
  }
  return "none";
}

const std::vector<std::string>& default_attribute_keys() {
  static const std::vector<std::string> keys = {"colour", "size", "material", "shape"};
  return keys;
}

namespace {

int ordinal_of(const std::string& text) {
  static constexpr std::array<const char*, 10> words = {"first", "second", "third",   "fourth",
                                                        "fifth", "sixth",  "seventh", "eighth",
                                                        "ninth", "tenth"};
  for (std::size_t i = 0; i < words.size(); ++i)
    if (text == words[i]) return static_cast<int>(i) + 1;
  try {
    std::size_t used = 0;
    const int n = std::stoi(text, &used);
    return used == text.size() && n > 0 ? n : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

bool matches(const Referent& words, const Object& o) {
  if (!words.cls.empty() && words.cls != o.cls) return false;
  for (const auto& [key, value] : words.attributes) {
    const auto it = o.attributes.find(key);
    if (it == o.attributes.end() || it->second != value) return false;
  }
  return true;
}

double interest_of(const std::map<std::string, double>& interest, const std::string& id) {
  const auto it = interest.find(id);
  return it == interest.end() ? 0.0 : it->second;
}

// Ids sorted by interest, most first (ties keep their order).
std::vector<std::string> by_interest(std::vector<std::string> ids,
                                     const std::map<std::string, double>& interest) {
  std::stable_sort(ids.begin(), ids.end(), [&](const std::string& a, const std::string& b) {
    return interest_of(interest, a) > interest_of(interest, b);
  });
  return ids;
}

Grounding asking(std::vector<std::string> candidates, std::string reason) {
  Grounding g;
  g.outcome = Outcome::ask;
  g.candidates = std::move(candidates);
  g.reason = std::move(reason);
  return g;
}

Grounding nothing(std::string reason) {
  Grounding g;
  g.reason = std::move(reason);
  return g;
}

// Picks among candidates (sorted by interest) by their share of interest: the best unless the
// runner-up is within the margin, then ask between all within it (at most three).
Grounding pick(const World& world, const std::vector<std::string>& candidates,
               const std::map<std::string, double>& interest, const GroundingOptions& options) {
  double total = 0;
  for (const auto& id : candidates) total += interest_of(interest, id);
  const auto share = [&](const std::string& id) {
    return total > 0 ? interest_of(interest, id) / total
                     : 1.0 / static_cast<double>(candidates.size());
  };
  const double best = share(candidates.front());
  std::vector<std::string> close = {candidates.front()};
  for (std::size_t i = 1; i < candidates.size() && close.size() < 3; ++i)
    if (best - share(candidates[i]) <= options.margin) close.push_back(candidates[i]);
  if (close.size() > 1) return asking(close, "candidates within the margin");
  Grounding g;
  g.outcome = Outcome::object;
  g.target = candidates.front();
  g.point = world.find(g.target)->position;
  g.probability = best;
  return g;
}

Grounding chosen(const World& world, const std::string& id, double probability) {
  Grounding g;
  g.outcome = Outcome::object;
  g.target = id;
  g.point = world.find(id)->position;
  g.probability = probability;
  return g;
}

std::string described(const Referent& words) {
  std::string text;
  for (const auto& [key, value] : words.attributes) text += value + " ";
  text += words.cls.empty() ? std::string("thing") : words.cls;
  if (words.side) text += std::string(" on the ") + pointing::to_string(*words.side);
  return text;
}

}  // namespace

Referent referent_from_slots(const std::vector<std::pair<std::string, std::string>>& slots,
                             const std::vector<std::string>& attribute_keys) {
  Referent r;
  for (const auto& [raw_key, value] : slots) {
    const std::string key = raw_key == "color" ? "colour" : raw_key;
    if (value.empty()) continue;
    if (key == "object") {
      r.cls = value == "one" || value == "thing" || value == "it" ? std::string() : value;
    } else if (key == "side") {
      r.side = pointing::parse_side(value);
    } else if (key == "ordinal") {
      r.ordinal = ordinal_of(value);
    } else if (key == "place" || key == "deixis") {
      r.place = r.place || value == "there" || value == "here" || value == "place";
    } else if (std::find(attribute_keys.begin(), attribute_keys.end(), key) !=
               attribute_keys.end()) {
      r.attributes[key] = value;
    }
  }
  return r;
}

std::vector<const Object*> left_to_right(const World& world, const std::vector<std::string>& ids,
                                         const Vec3& viewpoint) {
  std::vector<const Object*> objects;
  for (const auto& id : ids)
    if (const Object* o = world.find(id)) objects.push_back(o);
  if (objects.empty()) return objects;
  double cx = 0, cy = 0;
  for (const Object* o : objects) {
    cx += o->position.x;
    cy += o->position.y;
  }
  cx = cx / static_cast<double>(objects.size()) - viewpoint.x;
  cy = cy / static_cast<double>(objects.size()) - viewpoint.y;
  const double facing = std::hypot(cx, cy) > 1e-9 ? std::atan2(cy, cx) : 0.0;
  // Counter-clockwise from the facing direction is to the speaker's left (z up).
  const auto azimuth = [&](const Object* o) {
    const double a = std::atan2(o->position.y - viewpoint.y, o->position.x - viewpoint.x) - facing;
    return std::remainder(a, 2 * std::numbers::pi);
  };
  std::stable_sort(objects.begin(), objects.end(),
                   [&](const Object* a, const Object* b) { return azimuth(a) > azimuth(b); });
  return objects;
}

Grounding ground(const Referent& words, const World& world,
                 const std::map<std::string, double>& interest, const std::optional<Vec3>& floor,
                 const std::optional<Vec3>& viewpoint, const GroundingOptions& options) {
  // Left, right and order depend on where the speaker stands: without a viewpoint, no guess.
  if (!viewpoint && (words.side || words.ordinal > 0))
    return nothing("no one seen to tell left from right");
  const Vec3 eye = viewpoint.value_or(Vec3{});
  // What the words pick out: class and attributes, then side or place in the order.
  std::vector<std::string> named;
  for (const Object& o : world.objects)
    if (matches(words, o)) named.push_back(o.id);
  std::vector<std::string> worded = named;
  if ((words.side || words.ordinal > 0) && !named.empty()) {
    const auto ordered = left_to_right(world, named, eye);
    std::size_t index = words.ordinal > 0 ? static_cast<std::size_t>(words.ordinal - 1) : 0;
    if (index >= ordered.size())
      return nothing("there are only " + std::to_string(ordered.size()) + " of " +
                     described(words));
    if (words.side == pointing::Side::right) index = ordered.size() - 1 - index;  // from the right
    worded = {ordered[index]->id};
  }

  std::vector<std::string> pointed;
  for (const Object& o : world.objects)
    if (interest_of(interest, o.id) > options.interest_threshold_s) pointed.push_back(o.id);
  pointed = by_interest(pointed, interest);

  // "go there": the floor point, unless the pointing never met the floor.
  if (words.place && words.deictic_only() && floor) {
    Grounding g;
    g.outcome = Outcome::place;
    g.point = *floor;
    g.probability = 1;
    g.by_pointing = true;
    return g;
  }

  if (!pointed.empty()) {
    std::vector<std::string> both;
    for (const auto& id : pointed)
      if (std::find(worded.begin(), worded.end(), id) != worded.end()) both.push_back(id);
    if (!both.empty()) {
      Grounding g = pick(world, both, interest, options);
      g.by_pointing = true;
      return g;
    }
    if (worded.empty()) return nothing("nothing here is a " + described(words));
    // The words name something other than what is pointed at: ask between the two.
    const std::string said = by_interest(worded, interest).front();
    return asking({pointed.front(), said}, "the words and the pointing disagree");
  }

  // No pointing: the words alone (seed 003).
  if (words.deictic_only()) {
    if (words.place) return nothing("no pointing to say where");
    return nothing("no pointing to say which one");
  }
  if (worded.empty()) return nothing("nothing here is a " + described(words));
  if (worded.size() == 1) return chosen(world, worded.front(), 1.0);
  std::vector<std::string> ranked = by_interest(worded, interest);
  if (ranked.size() > 3) ranked.resize(3);
  return asking(ranked, "the words fit " + std::to_string(worded.size()) + " objects");
}

std::vector<std::string> distinguishing_names(const World& world,
                                              const std::vector<std::string>& ids,
                                              const Vec3& viewpoint) {
  std::vector<const Object*> objects;
  for (const auto& id : ids)
    if (const Object* o = world.find(id)) objects.push_back(o);
  std::set<std::string> classes;
  for (const Object* o : objects) classes.insert(o->cls);
  // The first attribute whose values all differ tells them apart.
  std::string key;
  for (const auto& candidate : {"colour", "size", "material", "shape"}) {
    std::set<std::string> values;
    for (const Object* o : objects)
      if (const auto it = o->attributes.find(candidate); it != o->attributes.end())
        values.insert(it->second);
    if (values.size() == objects.size()) {
      key = candidate;
      break;
    }
  }
  std::vector<std::string> names;
  const auto ordered = left_to_right(world, ids, viewpoint);
  for (const Object* o : objects) {
    if (!key.empty()) {
      names.push_back("the " + o->attributes.at(key) + " " + o->cls);
    } else if (classes.size() == objects.size()) {
      names.push_back("the " + o->cls);
    } else if (objects.size() == 2 && ordered.size() == 2) {
      names.push_back("the " + o->cls + (ordered.front() == o ? " on the left" : " on the right"));
    } else {
      names.push_back("the " + o->cls + " " + o->id);
    }
  }
  return names;
}

std::string question_between(const std::vector<std::string>& names) {
  if (names.empty()) return "Which one do you mean?";
  std::string text = "Do you mean ";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += names[i];
  }
  return text + "?";
}

}  // namespace beckon::deixis
