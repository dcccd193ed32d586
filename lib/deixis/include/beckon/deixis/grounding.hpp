// Grounding a referring expression in the world (seed 003's "Combining Language and Gesture"):
// the words filter by class and attributes ("the red box"), order ("the second chair") and side
// ("the box on the left"); objects that gathered enough interest while the person spoke are
// tried first, the rest when none of them matches; when two candidates stay within a margin, or
// the words name something other than what is pointed at, the answer is to ask.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "beckon/deixis/world.hpp"
#include "beckon/pointing/pointing.hpp"

namespace beckon::deixis {

// What the words say of the referent.
struct Referent {
  std::string cls;                                // "" = any class ("that one", "this", "there")
  std::map<std::string, std::string> attributes;  // colour = red, size = large
  std::optional<pointing::Side> side;             // "on the left / right", as the speaker sees it
  int ordinal = 0;                                // 1 = first from the speaker's left; 0 = none
  bool place = false;                             // "there": a point on the floor will do

  // Nothing but a demonstrative ("that one", "this", "there"): only a gesture can tell.
  bool deictic_only() const { return cls.empty() && attributes.empty() && !side && ordinal == 0; }
};

// An intent's slots as a referent: `object` (the class: box, chair; "one" and "thing" mean any),
// `side` (left / right), `ordinal` (1, 2, ... or first, second, ...), `place` or `deixis` =
// there / here (a location), and every slot named in attribute_keys (colour, size, ...). "color"
// is read as "colour". Other slots are ignored.
Referent referent_from_slots(const std::vector<std::pair<std::string, std::string>>& slots,
                             const std::vector<std::string>& attribute_keys);
// The keys referent_from_slots reads as attributes unless told otherwise.
const std::vector<std::string>& default_attribute_keys();

struct GroundingOptions {
  double interest_threshold_s = 0.3;  // seed 003: more interest than this = pointed at
  double margin = 0.2;  // ask when the runner-up's share of interest is within this of the best
};

enum class Outcome { object, place, ask, none };
const char* to_string(Outcome outcome);  // "object", "place", "ask", "none"

struct Grounding {
  Outcome outcome = Outcome::none;
  std::string target;                   // object: its id
  Vec3 point;                           // object: its centre; place: the floor point
  double probability = 0;               // object: its share of the candidates' interest
  std::vector<std::string> candidates;  // ask: the objects to ask between, best first
  std::string reason;                   // why it asked or found nothing; empty otherwise
  bool by_pointing = false;             // the pointing chose it (not the words alone)
};

// Grounds the words among the world's objects. interest = seconds per object id gathered over
// the utterance (Interest::all()); floor = where the pointing met the floor, if it did;
// viewpoint = the speaker (left, right and order are judged from there; without one, words with
// a side or an order ground nothing).
Grounding ground(const Referent& words, const World& world,
                 const std::map<std::string, double>& interest, const std::optional<Vec3>& floor,
                 const std::optional<Vec3>& viewpoint, const GroundingOptions& options);

// The objects of ids ordered from the speaker's left to right, as seen from viewpoint facing
// their centroid. Unknown ids are left out.
std::vector<const Object*> left_to_right(const World& world, const std::vector<std::string>& ids,
                                         const Vec3& viewpoint);

// How to name each of `ids` so the listener can tell them apart: "the red box", "the box on the
// left", "the second chair", or "the box box_3" when nothing else differs.
std::vector<std::string> distinguishing_names(const World& world,
                                              const std::vector<std::string>& ids,
                                              const Vec3& viewpoint);
// "Do you mean the red box or the blue box?" ("..., the green box or the blue box?" for more).
std::string question_between(const std::vector<std::string>& names);

}  // namespace beckon::deixis
