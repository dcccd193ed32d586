#include "beckon/speech/stream.hpp"

#include <chrono>
#include <cmath>
#include <vector>

namespace beckon::speech {

StreamRecognizer::StreamRecognizer(Recognizer& recognizer, StreamOptions options,
                                   std::function<bool(const std::string&)> complete)
    : recognizer_(recognizer),
      options_(options),
      complete_(std::move(complete)),
      endpointer_(options.endpointer),
      preroll_samples_(static_cast<std::size_t>(std::lround(options.preroll_ms * options.endpointer.sample_rate / 1000))) {}

bool StreamRecognizer::in_speech() const { return recognizer_.active(); }

void StreamRecognizer::reset() {
  recognizer_.abort();
  endpointer_.reset();
  pending_.clear();
  preroll_.clear();
  voiced_frames_ = 0;
}

void StreamRecognizer::note_voicing(std::span<const std::int16_t> frame) {
  const std::size_t window = static_cast<std::size_t>(options_.endpointer.sample_rate) * 30 / 1000;
  history_.insert(history_.end(), frame.begin(), frame.end());
  if (history_.size() > window) history_.erase(history_.begin(), history_.end() - static_cast<std::ptrdiff_t>(window));
  if (recognizer_.active() && history_.size() == window && window_is_voiced(history_, options_.endpointer.sample_rate))
    ++voiced_frames_;
}

StreamResult StreamRecognizer::finish(bool early) {
  const auto started = std::chrono::steady_clock::now();
  StreamResult r;
  r.recognition = recognizer_.end();
  r.voiced_ms = voiced_frames_ * options_.endpointer.frame_ms;
  voiced_frames_ = 0;
  // Hiss, a knock or a fan burst has no vowel: whatever the decoder made of it, nothing was said.
  if (r.voiced_ms < options_.min_voiced_ms) r.recognition = Recognition{};
  r.finish_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  r.early = early;
  r.decided_sample = position_;
  if (options_.push_to_talk) {
    r.speech_start_sample = ptt_start_;
    r.speech_end_sample = position_;
  } else {
    r.speech_start_sample = endpointer_.speech_start_sample();
    r.speech_end_sample = endpointer_.speech_end_sample();
  }
  return r;
}

void StreamRecognizer::feed_frame(std::span<const std::int16_t> frame, std::vector<StreamResult>& out) {
  const EndpointEvent event = endpointer_.feed_frame(frame);
  position_ += frame.size();
  note_voicing(frame);
  switch (event) {
    case EndpointEvent::speech_started: {
      recognizer_.begin();
      // The pre-roll holds the frames before this one; the endpointer started speech a few
      // frames back, and the onset of a word is quieter than its middle.
      const std::vector<std::int16_t> before(preroll_.begin(), preroll_.end());
      recognizer_.feed(before);
      recognizer_.feed(frame);
      preroll_.clear();
      return;
    }
    case EndpointEvent::none:
      break;
    case EndpointEvent::short_pause:
      if (recognizer_.active()) {
        recognizer_.feed(frame);
        if (complete_ && complete_(recognizer_.partial())) {
          // Ending here also resets the endpointer so the long pause does not end it again.
          out.push_back(finish(true));
          endpointer_.reset();
        }
        return;
      }
      break;
    case EndpointEvent::speech_ended:
      if (recognizer_.active()) {
        recognizer_.feed(frame);
        out.push_back(finish(false));
      }
      return;
    case EndpointEvent::discarded:
      recognizer_.abort();
      voiced_frames_ = 0;
      return;
  }
  if (recognizer_.active()) {
    recognizer_.feed(frame);
  } else {
    preroll_.insert(preroll_.end(), frame.begin(), frame.end());
    while (preroll_.size() > preroll_samples_) preroll_.pop_front();
  }
}

std::vector<StreamResult> StreamRecognizer::feed(std::span<const std::int16_t> mono) {
  std::vector<StreamResult> out;
  if (options_.push_to_talk) {
    if (!recognizer_.active()) {
      recognizer_.begin();
      ptt_start_ = position_;
    }
    recognizer_.feed(mono);
    position_ += mono.size();
    const std::size_t n = endpointer_.frame_samples();
    for (std::size_t i = 0; i + n <= mono.size(); i += n) note_voicing(mono.subspan(i, n));
    return out;
  }
  const std::size_t n = endpointer_.frame_samples();
  std::size_t i = 0;
  if (!pending_.empty()) {
    while (pending_.size() < n && i < mono.size()) pending_.push_back(mono[i++]);
    if (pending_.size() < n) return out;
    const std::vector<std::int16_t> frame = std::move(pending_);
    pending_.clear();
    feed_frame(frame, out);
  }
  for (; i + n <= mono.size(); i += n) feed_frame(mono.subspan(i, n), out);
  pending_.assign(mono.begin() + static_cast<std::ptrdiff_t>(i), mono.end());
  return out;
}

std::optional<StreamResult> StreamRecognizer::end_utterance() {
  if (!options_.push_to_talk && !pending_.empty() && recognizer_.active()) recognizer_.feed(pending_);
  pending_.clear();
  if (!recognizer_.active()) {
    endpointer_.reset();
    return std::nullopt;
  }
  StreamResult r = finish(false);
  endpointer_.reset();
  preroll_.clear();
  return r;
}

}  // namespace beckon::speech
