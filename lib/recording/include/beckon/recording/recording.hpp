// beckon recordings: bus traffic as JSON lines, written by `beckon record` (and `beckon run
// --bus-log`), played back by replay.file and skeleton.file.
//
//   {"format":"beckon-recording","version":1,"topics":[{"topic":"humans/bodies/skeleton",
//    "type":"beckon::msg::Skeleton","reliable":false,"latched":false}]}      <- header (optional)
//   {"t":1700000000000000000,"topic":"humans/bodies/skeleton","type":"beckon::msg::Skeleton",
//    "data":{...the sample as `beckon echo` prints it...}}                      <- one per sample
//
// t is the host time in ns when the sample was seen; replay keeps the gaps between samples.
// A line without "type" (older bus logs) takes the type its topic has in the header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/json.hpp"

namespace beckon::recording {

inline constexpr const char* kFormat = "beckon-recording";
inline constexpr int kVersion = 1;

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TopicInfo {
  std::string topic;
  std::string type;
  bool reliable = true;
  bool latched = false;
};

struct Sample {
  std::int64_t t_ns = 0;
  std::string topic;
  std::string type;
  Json data;
  std::size_t line = 0;  // line number in the file, for messages
};

inline std::string header_line(const std::vector<TopicInfo>& topics) {
  Json list = Json::array();
  for (const TopicInfo& t : topics) {
    Json o = Json::object();
    o["topic"] = Json(t.topic);
    o["type"] = Json(t.type);
    o["reliable"] = Json(t.reliable);
    o["latched"] = Json(t.latched);
    list.push_back(std::move(o));
  }
  Json h = Json::object();
  h["format"] = Json(kFormat);
  h["version"] = Json(kVersion);
  h["topics"] = std::move(list);
  return json::dump(h);
}

inline std::string sample_line(std::int64_t t_ns, const std::string& topic, const std::string& type, Json data) {
  Json line = Json::object();
  line["t"] = Json(static_cast<long long>(t_ns));
  line["topic"] = Json(topic);
  line["type"] = Json(type);
  line["data"] = std::move(data);
  return json::dump(line);
}

// Sets data.header.stamp (when the sample has a header) to t_ns: played back samples carry the
// time they are sent, as live ones do.
inline void restamp(Json& data, std::int64_t t_ns) {
  if (!data.is_object()) return;
  for (auto& [key, header] : json::to_object(data)) {
    if (key != "header" || !header.is_object()) continue;
    Json stamp = Json::object();
    stamp["sec"] = Json(static_cast<long long>(t_ns / 1'000'000'000));
    stamp["nanosec"] = Json(static_cast<long long>(t_ns % 1'000'000'000));
    header["stamp"] = std::move(stamp);
  }
}

// Reads a recording one sample at a time, so a long one never has to fit in memory. Errors
// name the file and line.
class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)), in_(file_) {
    if (!in_) throw RecordingError(file_.string() + ": cannot read the recording");
  }
  const std::filesystem::path& file() const { return file_; }
  const std::vector<TopicInfo>& topics() const { return topics_; }

  // The next sample, or nullopt at the end of the file.
  std::optional<Sample> next() {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      Json j;
      try {
        j = json::parse(text);
      } catch (const JsonError& e) {
        throw error(std::string("not a JSON line: ") + e.what());
      }
      if (!j.is_object()) throw error("not a JSON object");
      if (const Json* format = json::find(j, "format")) {
        read_header(j, *format);
        continue;
      }
      try {
        Sample s;
        s.line = line_;
        s.t_ns = json::to_int(json::at(j, "t"));
        s.topic = json::to_string(json::at(j, "topic"));
        if (const Json* type = json::find(j, "type")) s.type = json::to_string(*type);
        else
          for (const TopicInfo& t : topics_)
            if (t.topic == s.topic) s.type = t.type;
        if (s.type.empty()) throw error("no type for topic '" + s.topic + "' (neither on the line nor in the header)");
        s.data = json::at(j, "data");
        if (!s.data.is_object()) throw error("\"data\" must be an object");
        return s;
      } catch (const JsonError& e) {
        throw error(e.what());
      }
    }
    if (in_.bad()) throw error("read error");
    return std::nullopt;
  }

 private:
  RecordingError error(const std::string& what) const {
    return RecordingError(file_.string() + ":" + std::to_string(line_) + ": " + what);
  }

  void read_header(const Json& j, const Json& format) {
    if (!format.is_string() || json::to_string(format) != kFormat)
      throw error("not a beckon recording (\"format\" must be \"" + std::string(kFormat) + "\")");
    try {
      if (json::to_int(json::at(j, "version")) != kVersion)
        throw error("recording version " + std::to_string(json::to_int(json::at(j, "version"))) + "; this beckon reads version " +
                    std::to_string(kVersion));
      if (const Json* list = json::find(j, "topics"))
        for (const Json& t : json::to_array(*list)) {
          TopicInfo info{json::to_string(json::at(t, "topic")), json::to_string(json::at(t, "type"))};
          if (const Json* r = json::find(t, "reliable")) info.reliable = json::to_bool(*r);
          if (const Json* l = json::find(t, "latched")) info.latched = json::to_bool(*l);
          topics_.push_back(std::move(info));
        }
    } catch (const JsonError& e) {
      throw error(std::string("bad header: ") + e.what());
    }
  }

  std::filesystem::path file_;
  std::ifstream in_;
  std::size_t line_ = 0;
  std::vector<TopicInfo> topics_;
};

}  // namespace beckon::recording
