// The SDK's JSON rules over nlohmann::json (json.hpp) and the bus types' JSON codecs (msgs.cpp).
#include <cmath>
#include <cstring>
#include <set>

#include "beckon/json.hpp"
#include "beckon/msgs.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

// --- json.hpp --------------------------------------------------------------------------------

TEST(Json, ParseDumpRoundTrip) {
  const std::string text =
      R"({"a":[1,-2,3.5,1e-07,true,false,null],"s":"q\"b\\s/\b\f\n\r\t\u0001 é€","o":{},"e":[],)"
      R"("n":{"deep":{"er":[{"x":-0.25}]}},"big":9007199254740993,"neg":-9223372036854775808})";
  const Json v = json::parse(text);
  const std::string once = json::dump(v);
  const Json again = json::parse(once);
  EXPECT_EQ(again, v);
  EXPECT_EQ(json::dump(again), once);
  EXPECT_EQ(json::to_string(v.at("s")), std::string("q\"b\\s/\b\f\n\r\t\x01 \xC3\xA9\xE2\x82\xAC"));
  EXPECT_EQ(json::to_int(v.at("big")), 9007199254740993LL);  // integers stay exact, not doubles
  EXPECT_EQ(json::to_int(v.at("neg")), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(json::to_array(v.at("a")).size(), 7u);
  EXPECT_DOUBLE_EQ(json::to_double(json::to_array(v.at("n").at("deep").at("er"))[0].at("x")), -0.25);
}

TEST(Json, Escapes) {
  EXPECT_EQ(json::to_string(json::parse(R"("\"\\\/\b\f\n\r\t")")), "\"\\/\b\f\n\r\t");
  EXPECT_EQ(json::to_string(json::parse(R"("\u0041\u00e9\u20AC")")), "A\xC3\xA9\xE2\x82\xAC");
  // Outside the BMP JSON uses a surrogate pair; it must become one 4-byte UTF-8 sequence.
  EXPECT_EQ(json::to_string(json::parse(R"("\ud83d\ude00")")), "\xF0\x9F\x98\x80");
  EXPECT_EQ(json::to_string(json::parse(R"("x\uD834\uDD1Ey")")), "x\xF0\x9D\x84\x9Ey");
  // Raw UTF-8 passes through untouched, both ways.
  EXPECT_EQ(json::to_string(json::parse("\"\xF0\x9F\x98\x80\"")), "\xF0\x9F\x98\x80");
  EXPECT_EQ(json::dump(Json("\xF0\x9F\x98\x80")), "\"\xF0\x9F\x98\x80\"");
  // A lone surrogate is not a character.
  EXPECT_THROW(json::parse(R"("\ud83d")"), JsonError);
  EXPECT_THROW(json::parse(R"("\ud83dx")"), JsonError);
  EXPECT_THROW(json::parse(R"("\ude00")"), JsonError);
  // Writing: quotes, backslashes and control characters are escaped; '/' need not be.
  EXPECT_EQ(json::dump(Json("a\"b\\c/d\ne\tf\rg")), R"("a\"b\\c/d\ne\tf\rg")");
  EXPECT_EQ(json::dump(Json(std::string("\x01\x1f\b\f", 4))), R"("\u0001\u001f\b\f")");
  // Every byte below 0x20 survives a round trip.
  std::string all;
  for (int c = 1; c < 0x20; ++c) all += static_cast<char>(c);
  EXPECT_EQ(json::to_string(json::parse(json::dump(Json(all)))), all);
}

TEST(Json, DumpIsDeterministic) {
  Json o = Json::object();
  o["zebra"] = Json(1);
  o["apple"] = Json(2);
  o["mango"] = Json::array();
  o["mango"].push_back(Json(0.1));
  EXPECT_EQ(json::dump(o), R"({"zebra":1,"apple":2,"mango":[0.1]})");  // insertion order, no spaces
  EXPECT_EQ(json::dump(o), json::dump(json::parse(json::dump(o))));
  o["zebra"] = Json(3);  // replacing keeps the position
  EXPECT_EQ(json::dump(o), R"({"zebra":3,"apple":2,"mango":[0.1]})");
  // Numbers: shortest round-trip form; reals always look like reals.
  EXPECT_EQ(json::dump(Json(1.0)), "1.0");
  EXPECT_EQ(json::dump(Json(-0.0)), "-0.0");
  EXPECT_EQ(json::dump(Json(0.1)), "0.1");
  EXPECT_EQ(json::dump(Json(1.0 / 3)), "0.3333333333333333");
  EXPECT_EQ(json::dump(Json(1e21)), "1e+21");
  EXPECT_EQ(json::dump(Json(5e-324)), "5e-324");
  EXPECT_EQ(json::dump(Json(42)), "42");
  EXPECT_EQ(json::dump(Json(-7LL)), "-7");
  EXPECT_EQ(json::dump(Json(true)), "true");
  EXPECT_EQ(json::dump(Json()), "null");
  // Every double comes back bit-exact.
  for (double d : {0.1, 1.0 / 3, 2.0 / 3, 1e-300, 1.7976931348623157e308, 123456.789, -2.5e-8}) {
    EXPECT_EQ(json::to_double(json::parse(json::dump(Json(d)))), d) << json::dump(Json(d));
  }
  // JSON has no NaN or infinity: they are written as strings rather than lost.
  EXPECT_EQ(json::dump(Json(std::nan(""))), R"("NaN")");
  EXPECT_EQ(json::dump(Json(INFINITY)), R"("Infinity")");
  EXPECT_EQ(json::dump(Json(-INFINITY)), R"("-Infinity")");
}

TEST(Json, KindsAndAccessors) {
  EXPECT_TRUE(json::parse("3").is_number_integer());
  EXPECT_TRUE(json::parse("3.0").is_number_float());
  EXPECT_TRUE(json::parse("3e2").is_number_float());
  EXPECT_EQ(json::dump(json::parse("3.0")), "3.0");
  EXPECT_EQ(json::to_int(json::parse("2.0")), 2);
  EXPECT_THROW(json::to_int(json::parse("2.5")), JsonError);
  EXPECT_DOUBLE_EQ(json::to_double(json::parse("2")), 2.0);
  EXPECT_THROW(json::to_double(Json("x")), JsonError);
  EXPECT_THROW(json::to_string(Json(1)), JsonError);
  EXPECT_THROW(json::parse("{}").at("missing"), JsonError);
  EXPECT_EQ(json::find(json::parse("{}"), "missing"), nullptr);
  EXPECT_EQ(json::parse(R"({"a":1})").size(), 1u);
  EXPECT_EQ(json::parse("[1,2,3]").size(), 3u);
  EXPECT_STRNE(json::kind_name(Json(1)), json::kind_name(Json(1.0)));  // integer and real are different kinds
  try {
    json::to_string(Json(1));
  } catch (const JsonError& e) {
    EXPECT_STREQ(e.what(), "expected a string, got integer");
  }
}

TEST(Json, ParseErrors) {
  for (const char* bad : {"", "   ", "{", "[1 2]", "[1,]", R"({"a":1,})", R"({"a" 1})", R"({a:1})",
                          R"("abc)", "tru", "nul", "1 2", "+1", "-", "1.2.3", "01x", R"("\x")", R"("\u12")",
                          R"("\u12g4")", "\"a\nb\"", R"({"a":1,"a":2})", "[1]]"}) {
    EXPECT_THROW(json::parse(bad), JsonError) << "accepted: " << bad;
  }
  try {
    json::parse("[1, 2, oops]");
    ADD_FAILURE();
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("JSON column 8"), std::string::npos) << e.what();
  }
  std::string deep(100, '[');
  deep += std::string(100, ']');
  EXPECT_THROW(json::parse(deep), JsonError);  // nesting is bounded
  std::string ok(60, '[');
  ok += std::string(60, ']');
  EXPECT_NO_THROW(json::parse(ok));
}

// --- bus type codecs ---------------------------------------------------------------------------

// Owns one zeroed sample of a registered type.
class RawSample {
 public:
  explicit RawSample(const TypeSupport& t) : t_(t), p_(dds_alloc(t.descriptor->m_size)) {}
  ~RawSample() { dds_sample_free(p_, t_.descriptor, DDS_FREE_ALL); }
  RawSample(const RawSample&) = delete;
  RawSample& operator=(const RawSample&) = delete;
  void* get() { return p_; }

 private:
  const TypeSupport& t_;
  void* p_;
};

// Gives every leaf of a JSON skeleton (the encoding of a zeroed sample) a distinct value.
Json fill(const Json& skeleton, int& n) {
  switch (skeleton.type()) {
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return Json(static_cast<long long>(++n % 90 + 1));
    case Json::value_t::number_float: return Json(0.25 * ++n - 3.0);
    case Json::value_t::string: return Json("s" + std::to_string(++n) + " \"q\" \\ \n\t\x01 \xC3\xA9 /");
    case Json::value_t::boolean: return Json(++n % 2 == 1);
    case Json::value_t::array: {
      Json out = Json::array();
      for (const Json& item : json::to_array(skeleton)) out.push_back(fill(item, n));
      return out;
    }
    case Json::value_t::object: {
      Json out = Json::object();
      for (const auto& [k, v] : json::to_object(skeleton)) out[k] = fill(v, n);
      return out;
    }
    default: return Json();
  }
}

// Sequences are empty in a zeroed sample; give them elements.
void fill_sequences(std::string_view type, Json& v) {
  Json slots = json::parse(R"([{"key":"room","value":"kitchen"},{"key":"distance","value":"3"}])");
  if (type == "beckon::msg::Intent") {
    v["slots"] = slots;
    v["modalities"] = json::parse(R"(["text","speech","gesture"])");
  } else if (type == "beckon::msg::Utterance") {
    v["slots"] = slots;
  } else if (type == "beckon::msg::Ping") {
    v["payload"] = Json("AAF//w==");  // bytes 0, 1, 127, 255 as base64
    v["sent_ns"] = Json(-1234567890123LL);
  } else if (type == "beckon::msg::AudioChunk") {
    v["samples"] = json::parse("[0,1,-1,32767,-32768]");  // int16 limits survive the round trip
    v["sequence"] = Json(9007199254740993LL);
  } else if (type == "sensor_msgs::msg::dds_::JointState_") {
    v["name"] = json::parse(R"(["HeadPan","EyeLidLeft"])");
    v["position"] = json::parse("[45.5,-0.25]");
    v["velocity"] = json::parse("[1.5]");
    v["effort"] = json::parse("[]");
  } else if (type == "sensor_msgs::msg::dds_::PointCloud2_") {
    v["fields"] = json::parse(R"([{"name":"x","offset":0,"datatype":7,"count":1},{"name":"rgb","offset":12,"datatype":6,"count":1}])");
    v["data"] = Json("AAF/gP8=");  // uint8 limits 0, 1, 127, 128, 255 as base64
  } else if (type == "beckon::msg::HandPose") {
    v["distribution"] = json::parse(R"([{"label":"five","probability":0.75,"distance":12.5},{"label":"one","probability":0.25,"distance":40.0}])");
  } else if (type == "beckon::msg::World") {
    v["objects"] = json::parse(R"([{"id":"box1","category":"box","attributes":[{"key":"colour","value":"red"}],"position":{"x":1.5,"y":-0.25,"z":0.0},"extent":{"x":0.2,"y":0.2,"z":0.2}}])");
    v["removed"] = json::parse(R"(["chair2"])");
  } else if (type == "beckon::msg::Clarification") {
    v["candidates"] = json::parse(R"(["box1","box2"])");
  } else if (type == "beckon::msg::Health") {
    v["rejected"] = Json(4294967295LL);  // uint32 max
    v["heartbeat"] = Json(9007199254740993LL);
  }
}

Json skeleton_of(const TypeSupport& t) {
  RawSample zero(t);
  return t.to_json(zero.get());
}

// The path of the first real-number leaf, or empty when the type has none.
bool first_real(Json& v, std::vector<Json*>& path) {
  if (v.is_number_float()) {
    path.push_back(&v);
    return true;
  }
  if (v.is_array())
    for (Json& item : json::to_array(v))
      if (first_real(item, path)) return true;
  if (v.is_object())
    for (auto& [k, item] : json::to_object(v))
      if (first_real(item, path)) return true;
  return false;
}

TEST(Codec, RegistryIsComplete) {
  const auto& types = all_types();
  EXPECT_EQ(types.size(), 30u);
  std::set<std::string_view> names;
  for (const TypeSupport* t : types) {
    EXPECT_TRUE(names.insert(t->name).second) << "twice: " << t->name;
    EXPECT_EQ(find_type(t->name), t);
    ASSERT_NE(t->descriptor, nullptr);
    EXPECT_EQ(std::string_view(t->descriptor->m_typename), t->name);  // the IDL's own name
  }
  EXPECT_EQ(find_type("beckon::msg::Intent")->descriptor, &beckon_msg_Intent_desc);
  EXPECT_EQ(find_type("geometry_msgs::msg::dds_::Twist_")->descriptor, &geometry_msgs_msg_dds__Twist__desc);
  EXPECT_EQ(find_type("beckon::msg::Nope"), nullptr);
  EXPECT_EQ(find_type(""), nullptr);
  EXPECT_EQ(find_type(MsgTraits<beckon_msg_Health>::name)->descriptor, MsgTraits<beckon_msg_Health>::descriptor());
}

TEST(Codec, RoundTripEveryType) {
  for (const TypeSupport* t : all_types()) {
    SCOPED_TRACE(std::string(t->name));
    int n = 0;
    Json filled = fill(skeleton_of(*t), n);
    fill_sequences(t->name, filled);
    ASSERT_NE(filled, skeleton_of(*t));  // every leaf has a non-zero value now
    RawSample sample(*t);
    ASSERT_NO_THROW(t->from_json(filled, sample.get()));
    const Json back = t->to_json(sample.get());
    EXPECT_EQ(back, filled) << "in:  " << json::dump(filled) << "\nout: " << json::dump(back);
    EXPECT_EQ(json::dump(back), json::dump(filled));
    EXPECT_EQ(json::parse(json::dump(back)), filled);
    EXPECT_TRUE(t->all_finite(sample.get()));
  }
}

TEST(Codec, MissingMembersAreZeroAndStringsNeverNull) {
  for (const TypeSupport* t : all_types()) {
    SCOPED_TRACE(std::string(t->name));
    RawSample sample(*t);
    ASSERT_NO_THROW(t->from_json(Json::object(), sample.get()));
    EXPECT_EQ(t->to_json(sample.get()), skeleton_of(*t));
  }
  Sample<beckon_msg_Intent> intent;
  find_type("beckon::msg::Intent")->from_json(json::parse(R"({"action":"stop"})"), intent.get());
  ASSERT_NE(intent->text, nullptr);
  ASSERT_NE(intent->header.frame_id_, nullptr);
  EXPECT_STREQ(intent->text, "");
  EXPECT_STREQ(intent->action, "stop");
}

TEST(Codec, UnknownFieldIsAnErrorNamingIt) {
  for (const TypeSupport* t : all_types()) {
    SCOPED_TRACE(std::string(t->name));
    Json v = skeleton_of(*t);
    v["no_such_field"] = Json(1);
    RawSample sample(*t);
    try {
      t->from_json(v, sample.get());
      ADD_FAILURE() << "accepted an unknown field";
    } catch (const JsonError& e) {
      EXPECT_NE(std::string(e.what()).find("no_such_field"), std::string::npos) << e.what();
    }
  }
  // Deeper down, the error gives the path.
  const TypeSupport& intent = *find_type("beckon::msg::Intent");
  RawSample s(intent);
  try {
    intent.from_json(json::parse(R"({"header":{"stamp":{"secs":1}}})"), s.get());
    ADD_FAILURE() << "accepted header.stamp.secs";
  } catch (const JsonError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("header.stamp"), std::string::npos) << what;
    EXPECT_NE(what.find("'secs'"), std::string::npos) << what;
  }
  RawSample s2(intent);
  try {
    intent.from_json(json::parse(R"({"slots":[{"key":"a","value":"b"},{"key":"c","valu":"d"}]})"), s2.get());
    ADD_FAILURE() << "accepted slots[1].valu";
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("slots[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'valu'"), std::string::npos) << e.what();
  }
}

TEST(Codec, WrongValuesAreErrorsNamingTheField) {
  const auto error_of = [](std::string_view type, const char* json) -> std::string {
    const TypeSupport* found = find_type(type);
    if (!found) return "(no such type)";
    const TypeSupport& t = *found;
    RawSample s(t);
    try {
      t.from_json(json::parse(json), s.get());
    } catch (const JsonError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_NE(error_of("beckon::msg::Intent", R"({"confidence":"high"})").find("confidence"), std::string::npos);
  EXPECT_NE(error_of("beckon::msg::Intent", R"({"action":3})").find("action"), std::string::npos);
  EXPECT_NE(error_of("beckon::msg::Intent", R"({"modalities":"text"})").find("modalities"), std::string::npos);
  EXPECT_NE(error_of("beckon::msg::Intent", R"([])").find("expected an object"), std::string::npos);
  EXPECT_NE(error_of("builtin_interfaces::msg::dds_::Time_", R"({"nanosec":-1})").find("nanosec"), std::string::npos);
  EXPECT_NE(error_of("builtin_interfaces::msg::dds_::Time_", R"({"sec":3000000000})").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("builtin_interfaces::msg::dds_::Time_", R"({"sec":1.5})").find("sec"), std::string::npos);
  EXPECT_NE(error_of("beckon::msg::Ping", R"({"payload":[256]})").find("payload[0]"), std::string::npos);
  const std::string short_cov = error_of("nav_msgs::msg::dds_::Odometry_", R"({"pose":{"covariance":[1,2]}})");
  EXPECT_NE(short_cov.find("pose.covariance"), std::string::npos) << short_cov;
  EXPECT_NE(short_cov.find("36"), std::string::npos) << short_cov;
}

TEST(Codec, NonFiniteNumbers) {
  for (const TypeSupport* t : all_types()) {
    SCOPED_TRACE(std::string(t->name));
    for (const char* bad : {"NaN", "Infinity", "-Infinity"}) {
      Json v = skeleton_of(*t);
      std::vector<Json*> path;
      if (!first_real(v, path)) break;  // no floating-point field: always finite
      *path.back() = Json(bad);         // how JSON carries them
      RawSample s(*t);
      ASSERT_NO_THROW(t->from_json(v, s.get()));
      EXPECT_FALSE(t->all_finite(s.get())) << bad;
      EXPECT_NE(json::dump(t->to_json(s.get())).find(std::string("\"") + bad + "\""), std::string::npos);
    }
  }
  // Deep inside a fixed array as well.
  const TypeSupport& odom = *find_type("nav_msgs::msg::dds_::Odometry_");
  Json v = skeleton_of(odom);
  json::to_array(v["twist"]["covariance"])[35] = Json("NaN");
  RawSample s(odom);
  odom.from_json(v, s.get());
  EXPECT_FALSE(odom.all_finite(s.get()));
  // Other strings are no numbers.
  const TypeSupport& intent = *find_type("beckon::msg::Intent");
  RawSample s2(intent);
  EXPECT_THROW(intent.from_json(json::parse(R"({"confidence":"nan"})"), s2.get()), JsonError);
}

// Byte sequences (IDL octet and uint8) are one base64 string in JSON, as rosbridge writes uint8[]:
// RFC 4648's test vectors, every padding case, all 256 values.
TEST(Codec, ByteSequencesAreBase64Strings) {
  const TypeSupport& ping = *find_type("beckon::msg::Ping");
  const std::vector<std::pair<std::string, std::string>> vectors = {
      {"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},         {"foo", "Zm9v"},
      {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [text, base64] : vectors) {
    SCOPED_TRACE(text);
    RawSample s(ping);
    ping.from_json(Json::object({{"payload", Json(base64)}}), s.get());
    const auto& payload = static_cast<const beckon_msg_Ping*>(s.get())->payload;
    ASSERT_EQ(payload._length, text.size());
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(payload._buffer), payload._length), text);
    EXPECT_EQ(ping.to_json(s.get()).at("payload"), Json(base64));
    // Without its '=' padding it reads the same.
    std::string bare = base64;
    while (!bare.empty() && bare.back() == '=') bare.pop_back();
    RawSample s2(ping);
    ping.from_json(Json::object({{"payload", Json(bare)}}), s2.get());
    EXPECT_EQ(ping.to_json(s2.get()).at("payload"), Json(base64));
  }
  Sample<beckon_msg_Ping> all;
  all->payload._buffer = static_cast<std::uint8_t*>(dds_alloc(256));
  all->payload._maximum = all->payload._length = 256;
  all->payload._release = true;
  for (int i = 0; i < 256; ++i) all->payload._buffer[i] = static_cast<std::uint8_t>(255 - i);
  const Json j = ping.to_json(all.get());
  ASSERT_TRUE(j.at("payload").is_string());
  EXPECT_EQ(json::to_string(j.at("payload")).size(), 344u);  // 4 characters per 3 bytes, padded
  RawSample back(ping);
  ping.from_json(j, back.get());
  const auto& got = static_cast<const beckon_msg_Ping*>(back.get())->payload;
  ASSERT_EQ(got._length, 256u);
  EXPECT_EQ(std::memcmp(got._buffer, all->payload._buffer, 256), 0);
  // A cloud's data too (sequence<uint8> in ROS's layout).
  const TypeSupport& cloud = *find_type("sensor_msgs::msg::dds_::PointCloud2_");
  RawSample c(cloud);
  cloud.from_json(json::parse(R"({"width":1,"height":1,"data":"AACAPwAAAEAAAEBA"})"), c.get());
  const auto& data = static_cast<const sensor_msgs_msg_dds__PointCloud2_*>(c.get())->data_;
  ASSERT_EQ(data._length, 12u);
  float xyz[3];
  std::memcpy(xyz, data._buffer, sizeof xyz);
  EXPECT_EQ(xyz[0], 1.0f);
  EXPECT_EQ(xyz[2], 3.0f);
}

// Recordings made before base64, and hand-written JSON, carry bytes as arrays of numbers: they
// still read, and are written back as base64.
TEST(Codec, ByteSequencesStillReadNumberArrays) {
  const TypeSupport& ping = *find_type("beckon::msg::Ping");
  RawSample s(ping);
  ping.from_json(json::parse(R"({"seq":7,"payload":[102,111,111,98,97,114]})"), s.get());
  EXPECT_EQ(json::dump(ping.to_json(s.get())), R"({"seq":7,"sent_ns":0,"payload":"Zm9vYmFy"})");
  RawSample empty(ping);
  ping.from_json(json::parse(R"({"payload":[]})"), empty.get());
  EXPECT_EQ(static_cast<const beckon_msg_Ping*>(empty.get())->payload._length, 0u);
  EXPECT_EQ(ping.to_json(empty.get()).at("payload"), Json(""));
  // An old recorded cloud line, as `beckon record` wrote it before.
  const TypeSupport& cloud = *find_type("sensor_msgs::msg::dds_::PointCloud2_");
  RawSample c(cloud);
  cloud.from_json(json::parse(R"({"height":1,"width":1,"point_step":3,"row_step":3,"data":[0,128,255]})"), c.get());
  EXPECT_EQ(cloud.to_json(c.get()).at("data"), Json("AID/"));
}

TEST(Codec, BadBytesAreErrorsNamingTheField) {
  const auto error_of = [](const char* text) -> std::string {
    const TypeSupport& ping = *find_type("beckon::msg::Ping");
    RawSample s(ping);
    try {
      ping.from_json(json::parse(text), s.get());
    } catch (const JsonError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const auto has = [](const std::string& text, const char* part) { return text.find(part) != std::string::npos; };
  const std::string bad_char = error_of(R"({"payload":"Zm9v!mFy"})");
  EXPECT_TRUE(has(bad_char, "payload") && has(bad_char, "not base64") && has(bad_char, "character 4 is '!'")) << bad_char;
  const std::string url_safe = error_of(R"({"payload":"_-8="})");
  EXPECT_TRUE(has(url_safe, "payload") && has(url_safe, "character 0")) << url_safe;
  const std::string spaces = error_of(R"({"payload":"Zm9v YmFy"})");
  EXPECT_TRUE(has(spaces, "character 4")) << spaces;
  const std::string length = error_of(R"({"payload":"Zm9vY"})");  // 5 characters: no whole bytes
  EXPECT_TRUE(has(length, "payload") && has(length, "no whole number of bytes")) << length;
  const std::string padding = error_of(R"({"payload":"Zg="})");
  EXPECT_TRUE(has(padding, "no whole number of bytes")) << padding;
  const std::string middle = error_of(R"({"payload":"Zg==Zg=="})");
  EXPECT_TRUE(has(middle, "character 2 is '='")) << middle;
  const std::string bits = error_of(R"({"payload":"Zh=="})");  // 'h' leaves bits that are not zero
  EXPECT_TRUE(has(bits, "bits beyond the data")) << bits;
  const std::string number = error_of(R"({"payload":12})");
  EXPECT_TRUE(has(number, "payload") && has(number, "base64 string or an array of bytes")) << number;
  const std::string big = error_of(R"({"payload":[1,2,256]})");
  EXPECT_TRUE(has(big, "payload[2]") && has(big, "out of range")) << big;
  const std::string negative = error_of(R"({"payload":[-1]})");
  EXPECT_TRUE(has(negative, "payload[0]")) << negative;
  const std::string text = error_of(R"({"payload":[1,"2"]})");
  EXPECT_TRUE(has(text, "payload[1]")) << text;
}

TEST(Codec, SampleHelpers) {
  Sample<beckon_msg_Intent> intent;
  assign(intent->action, "navigate");
  assign(intent->slots, Slots{{"room", "kitchen"}, {"speed", "slow"}});
  assign(intent->modalities, std::vector<std::string>{"speech"});
  set_stamp(intent->header, 12'345'678'901LL, "map");
  EXPECT_EQ(slot(intent->slots, "room"), "kitchen");
  EXPECT_EQ(slot(intent->slots, "colour", "none"), "none");
  EXPECT_EQ(slots_of(intent->slots).size(), 2u);
  EXPECT_EQ(strings_of(intent->modalities), std::vector<std::string>{"speech"});
  EXPECT_EQ(stamp_ns(intent->header), 12'345'678'901LL);
  EXPECT_EQ(intent->header.stamp_.sec_, 12);
  EXPECT_EQ(intent->header.stamp_.nanosec_, 345'678'901u);
  const Json j = find_type("beckon::msg::Intent")->to_json(intent.get());
  EXPECT_EQ(json::to_string(j.at("header").at("frame_id")), "map");
  EXPECT_EQ(json::dump(j.at("slots")), R"([{"key":"room","value":"kitchen"},{"key":"speed","value":"slow"}])");
  // Moving hands the contents over once.
  Sample<beckon_msg_Intent> moved(std::move(intent));
  EXPECT_STREQ(moved->action, "navigate");
  EXPECT_EQ(intent->action, nullptr);
}

}  // namespace
}  // namespace beckon::test

