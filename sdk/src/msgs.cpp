// Field lists of every bus type, and the three generic walkers over them (to JSON, from JSON,
// finiteness). Adding a type means adding its IDL, one Fields<> specialisation and one registry
// line; the walkers need no change.
#include "beckon/msgs.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace beckon {
namespace {

template <class T>
struct Fields;  // Fields<T>::visit(visitor, sample) calls visitor(name, member) for each member

#define BECKON_FIELDS(CTYPE, ...)            \
  template <>                                \
  struct Fields<CTYPE> {                     \
    template <class V, class M>              \
    static void visit(V& v, M& m) {          \
      __VA_ARGS__;                           \
    }                                        \
  }
#define F(json_name, member) v(json_name, m.member)

BECKON_FIELDS(builtin_interfaces_msg_dds__Time_, F("sec", sec_); F("nanosec", nanosec_));
BECKON_FIELDS(std_msgs_msg_dds__Header_, F("stamp", stamp_); F("frame_id", frame_id_));
BECKON_FIELDS(std_msgs_msg_dds__String_, F("data", data_));
BECKON_FIELDS(std_msgs_msg_dds__Bool_, F("data", data_));
BECKON_FIELDS(geometry_msgs_msg_dds__Vector3_, F("x", x_); F("y", y_); F("z", z_));
BECKON_FIELDS(geometry_msgs_msg_dds__Point_, F("x", x_); F("y", y_); F("z", z_));
BECKON_FIELDS(geometry_msgs_msg_dds__Quaternion_, F("x", x_); F("y", y_); F("z", z_); F("w", w_));
BECKON_FIELDS(geometry_msgs_msg_dds__Pose_, F("position", position_); F("orientation", orientation_));
BECKON_FIELDS(geometry_msgs_msg_dds__PoseStamped_, F("header", header_); F("pose", pose_));
BECKON_FIELDS(geometry_msgs_msg_dds__PoseWithCovariance_, F("pose", pose_); F("covariance", covariance_));
BECKON_FIELDS(geometry_msgs_msg_dds__Twist_, F("linear", linear_); F("angular", angular_));
BECKON_FIELDS(geometry_msgs_msg_dds__TwistStamped_, F("header", header_); F("twist", twist_));
BECKON_FIELDS(geometry_msgs_msg_dds__TwistWithCovariance_, F("twist", twist_); F("covariance", covariance_));
BECKON_FIELDS(sensor_msgs_msg_dds__JointState_, F("header", header_); F("name", name_); F("position", position_);
              F("velocity", velocity_); F("effort", effort_));
BECKON_FIELDS(sensor_msgs_msg_dds__PointField_, F("name", name_); F("offset", offset_); F("datatype", datatype_);
              F("count", count_));
BECKON_FIELDS(sensor_msgs_msg_dds__PointCloud2_, F("header", header_); F("height", height_); F("width", width_);
              F("fields", fields_); F("is_bigendian", is_bigendian_); F("point_step", point_step_);
              F("row_step", row_step_); F("data", data_); F("is_dense", is_dense_));
BECKON_FIELDS(nav_msgs_msg_dds__Odometry_, F("header", header_); F("child_frame_id", child_frame_id_);
              F("pose", pose_); F("twist", twist_));
BECKON_FIELDS(beckon_msg_KeyValue, F("key", key); F("value", value));
BECKON_FIELDS(beckon_msg_Word, F("text", text); F("start", start); F("end", end);
              F("confidence", confidence));
BECKON_FIELDS(beckon_msg_Utterance, F("header", header); F("text", text); F("confidence", confidence);
              F("modality", modality); F("source", source); F("slots", slots); F("words", words);
              F("alternatives", alternatives); F("rule", rule); F("tags", tags);
              F("utterance_id", utterance_id); F("speech_start_ns", speech_start_ns);
              F("speech_end_ns", speech_end_ns); F("has_direction", has_direction);
              F("direction", direction));
BECKON_FIELDS(beckon_msg_Intent, F("header", header); F("action", action); F("slots", slots);
              F("confidence", confidence); F("modalities", modalities); F("source", source);
              F("text", text); F("speech_start_ns", speech_start_ns); F("speech_end_ns", speech_end_ns));
BECKON_FIELDS(beckon_msg_VelocityCommand, F("header", header); F("linear", linear);
              F("angular", angular); F("duration", duration); F("source", source));
BECKON_FIELDS(beckon_msg_Odometry, F("header", header); F("x", x); F("y", y); F("yaw", yaw);
              F("linear", linear); F("angular", angular));
BECKON_FIELDS(beckon_msg_Health, F("header", header); F("instance", instance); F("plugin", plugin);
              F("state", state); F("error", error); F("rejected", rejected);
              F("heartbeat", heartbeat));
BECKON_FIELDS(beckon_msg_AudioChunk, F("header", header); F("sample_rate", sample_rate);
              F("channels", channels); F("samples", samples); F("sequence", sequence);
              F("source", source); F("end_of_stream", end_of_stream);
              F("utterance_id", utterance_id));
BECKON_FIELDS(beckon_msg_SpeakingState, F("header", header); F("speaking", speaking); F("text", text);
              F("source", source));
BECKON_FIELDS(beckon_msg_SoundDirection, F("header", header); F("azimuth", azimuth);
              F("confidence", confidence); F("level_db", level_db); F("source", source));
BECKON_FIELDS(beckon_msg_Joint, F("name", name); F("position", position); F("confidence", confidence));
BECKON_FIELDS(beckon_msg_Skeleton, F("header", header); F("body_id", body_id); F("joints", joints);
              F("frame_index", frame_index); F("source", source); F("clip_id", clip_id);
              F("label", label); F("end_of_clip", end_of_clip));
BECKON_FIELDS(beckon_msg_ClassScore, F("label", label); F("probability", probability);
              F("distance", distance));
BECKON_FIELDS(beckon_msg_Gesture, F("header", header); F("body_id", body_id); F("label", label);
              F("confidence", confidence); F("rejected", rejected); F("reason", reason);
              F("distribution", distribution); F("start_ns", start_ns); F("end_ns", end_ns);
              F("clip_id", clip_id); F("expected", expected); F("source", source));
BECKON_FIELDS(beckon_msg_Pointing, F("header", header); F("body_id", body_id); F("hand", hand);
              F("angle", angle); F("origin", origin); F("ray", ray); F("confidence", confidence);
              F("held", held); F("source", source));
BECKON_FIELDS(beckon_msg_HandZones, F("header", header); F("body_id", body_id); F("left", left);
              F("right", right); F("source", source));
BECKON_FIELDS(beckon_msg_HandPose, F("header", header); F("body_id", body_id); F("hand", hand);
              F("label", label); F("confidence", confidence); F("rejected", rejected);
              F("reason", reason); F("zone", zone); F("position", position);
              F("distribution", distribution); F("points", points);
              F("nearest_distance", nearest_distance); F("expected", expected);
              F("source", source));
BECKON_FIELDS(beckon_msg_WorldObject, F("id", id); F("category", category);
              F("attributes", attributes); F("position", position); F("extent", extent));
BECKON_FIELDS(beckon_msg_World, F("header", header); F("objects", objects); F("removed", removed);
              F("revision", revision); F("source", source));
BECKON_FIELDS(beckon_msg_Clarification, F("header", header); F("state", state);
              F("question", question); F("candidates", candidates); F("chosen", chosen);
              F("reason", reason); F("text", text); F("source", source));
BECKON_FIELDS(beckon_msg_Ping, F("seq", seq); F("sent_ns", sent_ns); F("payload", payload));
#undef F
#undef BECKON_FIELDS

// Generated sequences all look like {_maximum, _length, _buffer, _release}.
template <class S>
concept DdsSequence = requires(S s) {
  s._maximum;
  s._length;
  s._buffer;
  s._release;
};

template <class T>
concept Reflected = requires { sizeof(Fields<T>); };

// A sequence of bytes (IDL octet and uint8, both uint8_t in C): JSON carries it as one base64
// string (RFC 4648, standard alphabet, padded), rosbridge's convention for uint8[], so a 640x480
// cloud is 6.5 MB of text instead of ~15 MB of numbers. Reading takes the string or, as older
// recordings and hand-written JSON have it, an array of numbers.
template <class S>
concept ByteSequence = DdsSequence<S> && std::is_same_v<std::remove_pointer_t<decltype(S::_buffer)>, std::uint8_t>;

constexpr char kBase64Alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(const std::uint8_t* bytes, std::size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    out += kBase64Alphabet[(v >> 18) & 63];
    out += kBase64Alphabet[(v >> 12) & 63];
    out += kBase64Alphabet[(v >> 6) & 63];
    out += kBase64Alphabet[v & 63];
  }
  if (const std::size_t rest = n - i; rest > 0) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (rest == 2 ? std::uint32_t{bytes[i + 1]} << 8 : 0);
    out += kBase64Alphabet[(v >> 18) & 63];
    out += kBase64Alphabet[(v >> 12) & 63];
    out += rest == 2 ? kBase64Alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// The bytes of a base64 string; the '=' padding may be left out, nothing else may be (no
// whitespace, no URL-safe alphabet). Throws json::Invalid naming the first bad character.
std::vector<std::uint8_t> base64_decode(std::string_view text) {
  static const auto table = [] {
    std::array<std::int8_t, 256> t{};
    t.fill(-1);
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kBase64Alphabet[i])] = static_cast<std::int8_t>(i);
    return t;
  }();
  std::size_t end = text.size();
  while (end > 0 && text.size() - end < 2 && text[end - 1] == '=') --end;  // at most two '='
  std::vector<std::uint8_t> out;
  out.reserve(end / 4 * 3 + 2);
  std::uint32_t acc = 0;
  int bits = 0;
  for (std::size_t i = 0; i < end; ++i) {
    const std::int8_t v = table[static_cast<unsigned char>(text[i])];
    if (v < 0) {
      const auto c = static_cast<unsigned char>(text[i]);
      throw json::Invalid("not base64: character " + std::to_string(i) + " is " +
                          (c >= 0x20 && c < 0x7f ? "'" + std::string(1, text[i]) + "'" : "byte " + std::to_string(c)));
    }
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  const std::size_t padding = text.size() - end;
  if (end % 4 == 1 || (padding > 0 && (end + padding) % 4 != 0))
    throw json::Invalid("not base64: " + std::to_string(text.size()) + " characters is no whole number of bytes");
  // The bits left over must be zero, as an encoder writes them: one string, one byte sequence.
  if ((acc & ((1u << bits) - 1)) != 0) throw json::Invalid("not base64: the last character has bits beyond the data");
  return out;
}

// --- to JSON -----------------------------------------------------------------------------
// JSON has no literal for NaN and infinities: they are written as the strings the decoder reads.
Json number_json(double value) {
  if (std::isfinite(value)) return Json(value);
  return Json(std::isnan(value) ? "NaN" : value > 0 ? "Infinity" : "-Infinity");
}

struct Encoder {
  Json out = Json::object();

  template <class T>
  static Json encode(const T& value) {
    if constexpr (std::is_same_v<T, char*>) {
      return Json(str(value));
    } else if constexpr (std::is_same_v<T, bool>) {
      return Json(value);
    } else if constexpr (std::is_floating_point_v<T>) {
      return number_json(static_cast<double>(value));
    } else if constexpr (std::is_integral_v<T>) {
      return Json(value);
    } else if constexpr (ByteSequence<T>) {
      return Json(base64_encode(value._buffer, value._length));
    } else if constexpr (DdsSequence<T>) {
      Json arr = Json::array();
      for (std::uint32_t i = 0; i < value._length; ++i) arr.push_back(encode(value._buffer[i]));
      return arr;
    } else if constexpr (std::is_array_v<T>) {
      Json arr = Json::array();
      for (const auto& item : value) arr.push_back(encode(item));
      return arr;
    } else {
      static_assert(Reflected<T>, "no Fields<> for this member type");
      Encoder nested;
      Fields<T>::visit(nested, value);
      return std::move(nested.out);
    }
  }

  template <class T>
  void operator()(const char* name, const T& member) {
    out[name] = encode(member);
  }
};

// --- from JSON ---------------------------------------------------------------------------
struct Decoder {
  const Json& in;
  std::string path;

  template <class T>
  static void decode(const Json& j, T& value, const std::string& where) {
    try {
      if constexpr (std::is_same_v<T, char*>) {
        assign(value, json::to_string(j));
      } else if constexpr (std::is_same_v<T, bool>) {
        value = json::to_bool(j);
      } else if constexpr (std::is_floating_point_v<T>) {
        // NaN/Inf arrive as strings (JSON has no literal for them) so tests can send them.
        if (j.is_string()) {
          const std::string& s = json::to_string(j);
          if (s == "NaN") value = std::nan("");
          else if (s == "Infinity") value = INFINITY;
          else if (s == "-Infinity") value = -INFINITY;
          else throw json::Invalid("expected a number, got string");
        } else {
          value = static_cast<T>(json::to_double(j));
        }
      } else if constexpr (std::is_integral_v<T>) {
        const std::int64_t i = json::to_int(j);
        if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
            (i > 0 && static_cast<std::uint64_t>(i) > std::numeric_limits<T>::max()))
          throw json::Invalid("integer out of range");
        value = static_cast<T>(i);
      } else if constexpr (ByteSequence<T>) {
        decode_bytes(j, value, where);
      } else if constexpr (DdsSequence<T>) {
        using Elem = std::remove_pointer_t<decltype(value._buffer)>;
        const Json::array_t& arr = json::to_array(j);
        if (arr.empty()) return;
        value._buffer = static_cast<Elem*>(dds_alloc(sizeof(Elem) * arr.size()));  // zeroed
        value._maximum = static_cast<std::uint32_t>(arr.size());
        value._release = true;
        for (std::size_t i = 0; i < arr.size(); ++i) {
          value._length = static_cast<std::uint32_t>(i + 1);  // so a throw frees what exists
          decode(arr[i], value._buffer[i], where + "[" + std::to_string(i) + "]");
        }
      } else if constexpr (std::is_array_v<T>) {
        const Json::array_t& arr = json::to_array(j);
        constexpr std::size_t n = std::extent_v<T>;
        if (arr.size() != n)
          throw json::Invalid("expected " + std::to_string(n) + " elements, got " + std::to_string(arr.size()));
        for (std::size_t i = 0; i < n; ++i) decode(arr[i], value[i], where + "[" + std::to_string(i) + "]");
      } else {
        if (!j.is_object()) throw json::Invalid("expected an object");
        Decoder nested{j, where};
        Fields<T>::visit(nested, value);
        // Every member given must be a field: a typo must not be silently ignored.
        for (const auto& [key, unused] : json::to_object(j)) {
          (void)unused;
          KnownField check{key};
          T probe{};
          Fields<T>::visit(check, probe);
          if (!check.found) throw json::Invalid("unknown field '" + key + "'");
        }
      }
    } catch (const JsonError& e) {
      const std::string msg = e.what();
      if (msg.rfind("field ", 0) == 0) throw;  // already located deeper down
      throw json::Invalid("field " + (where.empty() ? std::string("<sample>") : where) + ": " + msg);
    }
  }

  // A byte sequence from a base64 string or an array of numbers 0..255.
  template <class S>
  static void decode_bytes(const Json& j, S& value, const std::string& where) {
    const auto fill = [&value](std::size_t n) {
      value._buffer = static_cast<std::uint8_t*>(dds_alloc(n));
      value._maximum = value._length = static_cast<std::uint32_t>(n);
      value._release = true;
      return value._buffer;
    };
    const auto check_length = [](std::size_t n) {
      if (n > std::numeric_limits<std::uint32_t>::max())
        throw json::Invalid(std::to_string(n) + " bytes: a sequence holds at most 2^32 - 1");
    };
    if (j.is_string()) {
      const std::vector<std::uint8_t> bytes = base64_decode(json::to_string(j));
      check_length(bytes.size());
      if (!bytes.empty()) std::memcpy(fill(bytes.size()), bytes.data(), bytes.size());
      return;
    }
    if (!j.is_array()) throw json::detail::wrong_kind("a base64 string or an array of bytes", j);
    const Json::array_t& arr = json::to_array(j);
    check_length(arr.size());
    if (arr.empty()) return;
    // Checked element by element without building a path for each: old recordings of clouds
    // carry millions of them.
    std::uint8_t* out = fill(arr.size());
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const Json& item = arr[i];
      if (item.is_number_unsigned() && item.get<std::uint64_t>() <= 255) {
        out[i] = static_cast<std::uint8_t>(item.get<std::uint64_t>());
        continue;
      }
      std::uint8_t byte = 0;
      decode(item, byte, where + "[" + std::to_string(i) + "]");  // throws naming the element
      out[i] = byte;
    }
  }

  struct KnownField {
    const std::string& key;
    bool found = false;
    template <class T>
    void operator()(const char* name, const T&) {
      if (key == name) found = true;
    }
  };

  template <class T>
  void operator()(const char* name, T& member) {
    const std::string where = path.empty() ? std::string(name) : path + "." + name;
    if (const Json* j = json::find(in, name)) {
      decode(*j, member, where);
    } else if constexpr (std::is_same_v<T, char*>) {
      assign(member, "");  // absent strings are empty, never null
    } else if constexpr (Reflected<T>) {
      decode(Json::object(), member, where);  // fills nested strings
    }
  }
};

// --- finiteness --------------------------------------------------------------------------
struct FiniteCheck {
  bool ok = true;

  template <class T>
  void check(const T& value) {
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) ok = false;
    } else if constexpr (DdsSequence<T>) {
      for (std::uint32_t i = 0; i < value._length && ok; ++i) check(value._buffer[i]);
    } else if constexpr (std::is_array_v<T>) {
      for (const auto& item : value) check(item);
    } else if constexpr (Reflected<T>) {
      Fields<T>::visit(*this, value);
    }
  }
  template <class T>
  void operator()(const char*, const T& member) {
    check(member);
  }
};

template <class T>
TypeSupport make_support() {
  return TypeSupport{
      MsgTraits<T>::name,
      MsgTraits<T>::descriptor(),
      [](const void* sample) { return Encoder::encode(*static_cast<const T*>(sample)); },
      [](const Json& j, void* sample) { Decoder::decode(j, *static_cast<T*>(sample), std::string()); },
      [](const void* sample) {
        FiniteCheck c;
        c.check(*static_cast<const T*>(sample));
        return c.ok;
      }};
}

}  // namespace

const std::vector<const TypeSupport*>& all_types() {
  static const TypeSupport supports[] = {
      make_support<builtin_interfaces_msg_dds__Time_>(),
      make_support<std_msgs_msg_dds__Header_>(),
      make_support<std_msgs_msg_dds__String_>(),
      make_support<std_msgs_msg_dds__Bool_>(),
      make_support<geometry_msgs_msg_dds__Vector3_>(),
      make_support<geometry_msgs_msg_dds__Point_>(),
      make_support<geometry_msgs_msg_dds__Quaternion_>(),
      make_support<geometry_msgs_msg_dds__Pose_>(),
      make_support<geometry_msgs_msg_dds__PoseStamped_>(),
      make_support<geometry_msgs_msg_dds__Twist_>(),
      make_support<geometry_msgs_msg_dds__TwistStamped_>(),
      make_support<sensor_msgs_msg_dds__JointState_>(),
      make_support<sensor_msgs_msg_dds__PointCloud2_>(),
      make_support<nav_msgs_msg_dds__Odometry_>(),
      make_support<beckon_msg_Utterance>(),
      make_support<beckon_msg_Intent>(),
      make_support<beckon_msg_VelocityCommand>(),
      make_support<beckon_msg_Odometry>(),
      make_support<beckon_msg_Health>(),
      make_support<beckon_msg_AudioChunk>(),
      make_support<beckon_msg_SpeakingState>(),
      make_support<beckon_msg_SoundDirection>(),
      make_support<beckon_msg_Skeleton>(),
      make_support<beckon_msg_Gesture>(),
      make_support<beckon_msg_Pointing>(),
      make_support<beckon_msg_HandZones>(),
      make_support<beckon_msg_HandPose>(),
      make_support<beckon_msg_World>(),
      make_support<beckon_msg_Clarification>(),
      make_support<beckon_msg_Ping>(),
  };
  static const std::vector<const TypeSupport*> list = [] {
    std::vector<const TypeSupport*> v;
    for (const auto& s : supports) v.push_back(&s);
    return v;
  }();
  return list;
}

const TypeSupport* find_type(std::string_view type_name) {
  for (const TypeSupport* t : all_types())
    if (t->name == type_name) return t;
  return nullptr;
}

}  // namespace beckon
