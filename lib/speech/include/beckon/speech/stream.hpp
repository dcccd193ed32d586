// A continuous stream into utterances: the endpointer cuts it, a pre-roll keeps the start of
// each word, and the recogniser scores each cut. Push-to-talk skips the endpointer: the
// caller says where an utterance ends.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "beckon/speech/endpointer.hpp"
#include "beckon/speech/recognizer.hpp"

namespace beckon::speech {

struct StreamOptions {
  EndpointerOptions endpointer;
  double preroll_ms = 250;    // audio before the detected start, fed too (onsets are quiet)
  bool push_to_talk = false;  // no endpointing: an utterance is everything until end_utterance()
  double min_voiced_ms = 30;  // less voicing than this (no vowel) is not speech: nothing is heard
};

struct StreamResult {
  Recognition recognition;
  std::uint64_t speech_start_sample = 0;  // stream positions (samples since the stream began)
  std::uint64_t speech_end_sample = 0;    // end of the last loud frame
  std::uint64_t decided_sample = 0;       // where the end was decided (>= speech_end_sample)
  double finish_ms = 0;                   // wall time spent finishing (decoder end + scoring)
  bool early = false;                     // ended at a short pause because the sentence was complete
  double voiced_ms = 0;                   // voiced audio in the utterance (vowels)
};

class StreamRecognizer {
 public:
  // `complete` says whether a partial hypothesis is a whole sentence of the grammar; with it
  // the stream may end an utterance at a short pause instead of waiting for the long one.
  StreamRecognizer(Recognizer& recognizer, StreamOptions options,
                   std::function<bool(const std::string&)> complete = {});

  // Feeds mono 16-bit audio; returns the utterances that ended inside it.
  std::vector<StreamResult> feed(std::span<const std::int16_t> mono);
  // Ends the utterance in progress (end of a file, push-to-talk release), if there is one.
  std::optional<StreamResult> end_utterance();
  // Drops everything in progress (for example while the robot itself speaks).
  void reset();
  bool in_speech() const;
  std::uint64_t position() const { return position_; }

 private:
  StreamResult finish(bool early);
  void feed_frame(std::span<const std::int16_t> frame, std::vector<StreamResult>& out);

  Recognizer& recognizer_;
  StreamOptions options_;
  std::function<bool(const std::string&)> complete_;
  Endpointer endpointer_;
  std::vector<std::int16_t> pending_;  // samples short of a whole frame
  std::deque<std::int16_t> preroll_;
  std::size_t preroll_samples_;
  std::uint64_t position_ = 0;
  std::uint64_t ptt_start_ = 0;
  std::vector<std::int16_t> history_;  // the last 30 ms, for the voicing check
  int voiced_frames_ = 0;              // in the utterance in progress
  void note_voicing(std::span<const std::int16_t> frame);
};

}  // namespace beckon::speech
