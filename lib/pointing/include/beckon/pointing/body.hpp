// beckon::msg::Skeleton -> pointing::Body (the plugin and the benchmarks). Kept apart from
// pointing.hpp so the geometry library stays free of the bus types.
#pragma once

#include "beckon/msgs.hpp"
#include "beckon/pointing/pointing.hpp"

namespace beckon::pointing {

inline Body body_of(const beckon_msg_Skeleton& s) {
  Body body;
  body.time_ns = stamp_ns(s.header);
  for (std::uint32_t i = 0; i < s.joints._length; ++i) {
    const beckon_msg_Joint& j = s.joints._buffer[i];
    body.set(str(j.name), {j.position.x_, j.position.y_, j.position.z_, j.confidence});
  }
  return body;
}

}  // namespace beckon::pointing
