// Bus message types (generated from sdk/idl by idlc into libbeckon_msgs) and what the SDK knows
// about each: its DDS type name, descriptor, JSON codec and a finiteness check.
#pragma once

#include <dds/dds.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beckon/idl/beckon.h"
#include "beckon/idl/ros.h"
#include "beckon/json.hpp"

namespace beckon {

// Everything the host and SDK need to handle one message type generically.
struct TypeSupport {
  std::string_view name;  // DDS type name
  const dds_topic_descriptor_t* descriptor;
  // Sample as JSON (ROS field names without the trailing '_').
  Json (*to_json)(const void* sample);
  // Fill a zeroed sample from JSON; throws JsonError naming the field. Members left out keep
  // their zero value. The caller frees contents with dds_sample_free(DDS_FREE_CONTENTS).
  void (*from_json)(const Json& json, void* sample);
  // False when any floating-point field is NaN or infinite.
  bool (*all_finite)(const void* sample);
};

// The registry of every bus type (libbeckon_msgs); nullptr for an unknown name.
const TypeSupport* find_type(std::string_view type_name);
const std::vector<const TypeSupport*>& all_types();

// Compile-time link between a generated C struct and its type name.
template <class T>
struct MsgTraits;

#define BECKON_MSG_TRAITS(CTYPE, NAME)                                              \
  template <>                                                                       \
  struct MsgTraits<CTYPE> {                                                         \
    static constexpr std::string_view name = NAME;                                  \
    static const dds_topic_descriptor_t* descriptor() { return &CTYPE##_desc; }    \
  }

BECKON_MSG_TRAITS(builtin_interfaces_msg_dds__Time_, "builtin_interfaces::msg::dds_::Time_");
BECKON_MSG_TRAITS(std_msgs_msg_dds__Header_, "std_msgs::msg::dds_::Header_");
BECKON_MSG_TRAITS(std_msgs_msg_dds__String_, "std_msgs::msg::dds_::String_");
BECKON_MSG_TRAITS(std_msgs_msg_dds__Bool_, "std_msgs::msg::dds_::Bool_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__Vector3_, "geometry_msgs::msg::dds_::Vector3_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__Point_, "geometry_msgs::msg::dds_::Point_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__Quaternion_, "geometry_msgs::msg::dds_::Quaternion_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__Pose_, "geometry_msgs::msg::dds_::Pose_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__PoseStamped_, "geometry_msgs::msg::dds_::PoseStamped_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__Twist_, "geometry_msgs::msg::dds_::Twist_");
BECKON_MSG_TRAITS(geometry_msgs_msg_dds__TwistStamped_, "geometry_msgs::msg::dds_::TwistStamped_");
BECKON_MSG_TRAITS(sensor_msgs_msg_dds__JointState_, "sensor_msgs::msg::dds_::JointState_");
BECKON_MSG_TRAITS(sensor_msgs_msg_dds__PointCloud2_, "sensor_msgs::msg::dds_::PointCloud2_");
BECKON_MSG_TRAITS(nav_msgs_msg_dds__Odometry_, "nav_msgs::msg::dds_::Odometry_");
BECKON_MSG_TRAITS(beckon_msg_Utterance, "beckon::msg::Utterance");
BECKON_MSG_TRAITS(beckon_msg_Intent, "beckon::msg::Intent");
BECKON_MSG_TRAITS(beckon_msg_VelocityCommand, "beckon::msg::VelocityCommand");
BECKON_MSG_TRAITS(beckon_msg_Odometry, "beckon::msg::Odometry");
BECKON_MSG_TRAITS(beckon_msg_Health, "beckon::msg::Health");
BECKON_MSG_TRAITS(beckon_msg_AudioChunk, "beckon::msg::AudioChunk");
BECKON_MSG_TRAITS(beckon_msg_SpeakingState, "beckon::msg::SpeakingState");
BECKON_MSG_TRAITS(beckon_msg_SoundDirection, "beckon::msg::SoundDirection");
BECKON_MSG_TRAITS(beckon_msg_Skeleton, "beckon::msg::Skeleton");
BECKON_MSG_TRAITS(beckon_msg_Gesture, "beckon::msg::Gesture");
BECKON_MSG_TRAITS(beckon_msg_Pointing, "beckon::msg::Pointing");
BECKON_MSG_TRAITS(beckon_msg_HandZones, "beckon::msg::HandZones");
BECKON_MSG_TRAITS(beckon_msg_HandPose, "beckon::msg::HandPose");
BECKON_MSG_TRAITS(beckon_msg_World, "beckon::msg::World");
BECKON_MSG_TRAITS(beckon_msg_Clarification, "beckon::msg::Clarification");
BECKON_MSG_TRAITS(beckon_msg_Ping, "beckon::msg::Ping");
#undef BECKON_MSG_TRAITS

// The JSON codec and finiteness check of a bus type known at compile time.
template <class T>
const TypeSupport& type_support_of() {
  static const TypeSupport* support = find_type(MsgTraits<T>::name);
  return *support;
}

// Owns one sample and frees what its strings and sequences allocated. Move-only.
template <class T>
class Sample {
 public:
  Sample() { std::memset(&value_, 0, sizeof value_); }
  ~Sample() { release(); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&& other) noexcept {
    std::memcpy(&value_, &other.value_, sizeof value_);
    std::memset(&other.value_, 0, sizeof other.value_);
  }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      release();
      std::memcpy(&value_, &other.value_, sizeof value_);
      std::memset(&other.value_, 0, sizeof other.value_);
    }
    return *this;
  }
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T* get() { return &value_; }
  const T* get() const { return &value_; }

 private:
  void release() {
    dds_sample_free(&value_, MsgTraits<T>::descriptor(), DDS_FREE_CONTENTS);
    std::memset(&value_, 0, sizeof value_);
  }
  T value_;
};

// --- helpers for the generated C structs -------------------------------------------------

inline std::string_view str(const char* s) { return s ? std::string_view(s) : std::string_view(); }

// Replace a generated string member with a copy of text (allocated the way DDS frees it).
inline void assign(char*& field, std::string_view text) {
  dds_free(field);
  auto* copy = static_cast<char*>(dds_alloc(text.size() + 1));
  std::memcpy(copy, text.data(), text.size());
  copy[text.size()] = '\0';
  field = copy;
}

inline void set_stamp(std_msgs_msg_dds__Header_& header, std::int64_t ns, std::string_view frame) {
  header.stamp_.sec_ = static_cast<std::int32_t>(ns / 1'000'000'000);
  header.stamp_.nanosec_ = static_cast<std::uint32_t>(ns % 1'000'000'000);
  assign(header.frame_id_, frame);
}

inline std::int64_t stamp_ns(const std_msgs_msg_dds__Header_& header) {
  return std::int64_t{header.stamp_.sec_} * 1'000'000'000 + header.stamp_.nanosec_;
}

using Slots = std::vector<std::pair<std::string, std::string>>;

inline void assign(dds_sequence_beckon_msg_KeyValue& seq, const Slots& slots) {
  for (std::uint32_t i = 0; i < seq._length; ++i) {
    dds_free(seq._buffer[i].key);
    dds_free(seq._buffer[i].value);
  }
  dds_free(seq._buffer);
  std::memset(&seq, 0, sizeof seq);
  if (slots.empty()) return;
  seq._buffer = static_cast<beckon_msg_KeyValue*>(
      dds_alloc(sizeof(beckon_msg_KeyValue) * slots.size()));  // dds_alloc zeroes
  seq._maximum = seq._length = static_cast<std::uint32_t>(slots.size());
  seq._release = true;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    assign(seq._buffer[i].key, slots[i].first);
    assign(seq._buffer[i].value, slots[i].second);
  }
}

inline void assign(dds_sequence_string& seq, const std::vector<std::string>& items) {
  for (std::uint32_t i = 0; i < seq._length; ++i) dds_free(seq._buffer[i]);
  dds_free(seq._buffer);
  std::memset(&seq, 0, sizeof seq);
  if (items.empty()) return;
  seq._buffer = static_cast<char**>(dds_alloc(sizeof(char*) * items.size()));
  seq._maximum = seq._length = static_cast<std::uint32_t>(items.size());
  seq._release = true;
  for (std::size_t i = 0; i < items.size(); ++i) assign(seq._buffer[i], items[i]);
}

inline void assign(dds_sequence_double& seq, const std::vector<double>& items) {
  dds_free(seq._buffer);
  std::memset(&seq, 0, sizeof seq);
  if (items.empty()) return;
  seq._buffer = static_cast<double*>(dds_alloc(sizeof(double) * items.size()));
  seq._maximum = seq._length = static_cast<std::uint32_t>(items.size());
  seq._release = true;
  std::memcpy(seq._buffer, items.data(), sizeof(double) * items.size());
}

inline Slots slots_of(const dds_sequence_beckon_msg_KeyValue& seq) {
  Slots out;
  for (std::uint32_t i = 0; i < seq._length; ++i)
    out.emplace_back(str(seq._buffer[i].key), str(seq._buffer[i].value));
  return out;
}

// Value of a slot, or fallback when the key is absent.
inline std::string slot(const dds_sequence_beckon_msg_KeyValue& seq, std::string_view key,
                        std::string_view fallback = {}) {
  for (std::uint32_t i = 0; i < seq._length; ++i)
    if (str(seq._buffer[i].key) == key) return std::string(str(seq._buffer[i].value));
  return std::string(fallback);
}

// The intent that answers an utterance: its confidence, modality and words carried over.
inline Sample<beckon_msg_Intent> intent_for(const beckon_msg_Utterance& utterance, std::string_view action,
                                            const Slots& slots, std::string_view source, std::int64_t stamp_ns) {
  Sample<beckon_msg_Intent> intent;
  set_stamp(intent->header, stamp_ns, "");
  assign(intent->action, action);
  assign(intent->slots, slots);
  intent->confidence = utterance.confidence;
  const std::string_view modality = str(utterance.modality);
  assign(intent->modalities,
         modality.empty() ? std::vector<std::string>{} : std::vector<std::string>{std::string(modality)});
  assign(intent->source, source);
  assign(intent->text, str(utterance.text));
  intent->speech_start_ns = utterance.speech_start_ns;
  intent->speech_end_ns = utterance.speech_end_ns;
  return intent;
}

inline std::vector<std::string> strings_of(const dds_sequence_string& seq) {
  std::vector<std::string> out;
  for (std::uint32_t i = 0; i < seq._length; ++i) out.emplace_back(str(seq._buffer[i]));
  return out;
}

}  // namespace beckon
