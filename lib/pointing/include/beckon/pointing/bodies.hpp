// Per-body state of a recogniser or fusion plugin, for at most `capacity` bodies: a body id never
// heard before takes the place of the one not heard from for longest (ROS4HRI body ids change
// whenever tracking is lost, so a long run would otherwise keep every id it ever saw).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

namespace beckon::pointing {

template <class State>
class BodyTable {
 public:
  explicit BodyTable(std::size_t capacity) : capacity_(capacity) {}

  // The state of body `id`; make() gives a new body's first state.
  template <class Make>
  State& of(const std::string& id, Make make) {
    if (const auto it = entries_.find(id); it != entries_.end()) {
      it->second.last_heard = ++heard_;
      return it->second.state;
    }
    if (entries_.size() >= capacity_ && !entries_.empty()) {
      auto oldest = entries_.begin();
      for (auto e = entries_.begin(); e != entries_.end(); ++e)
        if (e->second.last_heard < oldest->second.last_heard) oldest = e;
      entries_.erase(oldest);
    }
    return entries_.emplace(id, Entry{make(), ++heard_}).first->second.state;
  }

  // fn(id, state) for every body kept.
  template <class F>
  void for_each(F&& fn) {
    for (auto& [id, entry] : entries_) fn(id, entry.state);
  }
  template <class F>
  void for_each(F&& fn) const {
    for (const auto& [id, entry] : entries_) fn(id, entry.state);
  }
  std::size_t size() const { return entries_.size(); }
  void clear() { entries_.clear(); }

 private:
  struct Entry {
    State state;
    std::uint64_t last_heard = 0;
  };
  std::size_t capacity_;
  std::map<std::string, Entry> entries_;
  std::uint64_t heard_ = 0;
};

}  // namespace beckon::pointing
