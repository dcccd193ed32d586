// beckon::msg::World <-> deixis::World (world.objects, fusion.grounding and the benchmarks). Kept
// apart from world.hpp so the grounding library stays free of the bus types.
#pragma once

#include <cstring>

#include "beckon/deixis/world.hpp"
#include "beckon/msgs.hpp"

namespace beckon::deixis {

inline Object object_of(const beckon_msg_WorldObject& m) {
  Object o;
  o.id = std::string(str(m.id));
  o.cls = std::string(str(m.category));
  for (const auto& [key, value] : slots_of(m.attributes)) o.attributes[key] = value;
  o.position = {m.position.x_, m.position.y_, m.position.z_};
  o.extent = {m.extent.x_, m.extent.y_, m.extent.z_};
  return o;
}

// The objects of a World message (a whole world, or an update's), in its order.
inline std::vector<Object> objects_of(const beckon_msg_World& m) {
  std::vector<Object> out;
  out.reserve(m.objects._length);
  for (std::uint32_t i = 0; i < m.objects._length; ++i)
    out.push_back(object_of(m.objects._buffer[i]));
  return out;
}

// Fills a zeroed World message with the world's frame and objects.
inline void fill(beckon_msg_World& m, const World& world, std::int64_t stamp_ns) {
  set_stamp(m.header, stamp_ns, world.frame);
  const std::size_t n = world.objects.size();
  if (n == 0) return;
  m.objects._buffer =
      static_cast<beckon_msg_WorldObject*>(dds_alloc(sizeof(beckon_msg_WorldObject) * n));
  std::memset(m.objects._buffer, 0, sizeof(beckon_msg_WorldObject) * n);
  m.objects._maximum = m.objects._length = static_cast<std::uint32_t>(n);
  m.objects._release = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Object& o = world.objects[i];
    beckon_msg_WorldObject& out = m.objects._buffer[i];
    assign(out.id, o.id);
    assign(out.category, o.cls);
    assign(out.attributes, Slots(o.attributes.begin(), o.attributes.end()));
    out.position = {o.position.x, o.position.y, o.position.z};
    out.extent = {o.extent.x, o.extent.y, o.extent.z};
  }
}

}  // namespace beckon::deixis
