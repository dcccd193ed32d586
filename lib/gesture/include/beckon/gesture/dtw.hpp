// Multi-dimensional dynamic time warping for gesture recognition (seed 000): the normalised
// distance D(X, Y) = g(n, m) / (n + m) with g(i, j) = d(i, j) + min(g(i, j-1), g(i-1, j-1),
// g(i-1, j)) and d the Euclidean distance between frames; an optional Sakoe-Chiba band; lower
// bounds (LB_Kim, LB_Keogh, per-class envelopes, row and column minima) and early abandoning
// for an exact nearest-template search over a prepared TemplateIndex; and the anti-diagonal
// (wavefront) evaluation on a thread pool for long sequences. Every variant gives bit-identical
// distances: each cell is computed by the same expression.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::gesture {

class DtwError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A time series of frames, each `dims` values (frame-major). Values must be finite.
class Sequence {
 public:
  Sequence() = default;
  Sequence(std::size_t dims, std::vector<float> values);  // throws DtwError on bad sizes/NaN
  std::size_t dims() const { return dims_; }
  std::size_t length() const { return dims_ == 0 ? 0 : values_.size() / dims_; }
  std::span<const float> frame(std::size_t i) const { return {values_.data() + i * dims_, dims_}; }
  const std::vector<float>& values() const { return values_; }

 private:
  std::size_t dims_ = 0;
  std::vector<float> values_;
};

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct DtwOptions {
  // Sakoe-Chiba half-width in frames around the (length-scaled) diagonal; negative = no band.
  int band = -1;
};

// Whether cell (i, j) of an n x m table lies inside the band.
bool in_band(std::size_t i, std::size_t j, std::size_t n, std::size_t m, int band);

// Full DTW, row by row. +inf when the band leaves no path (or a sequence is empty).
double dtw(const Sequence& query, const Sequence& reference, const DtwOptions& options = {});

// The same, abandoned as soon as the distance is certain to exceed `limit` (lower bounds from the
// row and column minima of the frame distances, and cells whose cost plus those bounds for the
// rest of the path exceed it are not continued): returns the exact distance, or +inf only when
// it exceeds `limit`.
double dtw_bounded(const Sequence& query, const Sequence& reference, const DtwOptions& options, double limit);

// Lower bounds of dtw() on the same normalised scale: LB_Kim from the first and last frames,
// LB_Keogh from the distance of each query frame to the bounding box of the reference frames
// its band allows.
double lb_kim(const Sequence& query, const Sequence& reference);
double lb_keogh(const Sequence& query, const Sequence& reference, const DtwOptions& options = {});

// A fixed set of worker threads that evaluates DTW tables anti-diagonal by anti-diagonal.
class WavefrontPool {
 public:
  explicit WavefrontPool(unsigned threads);
  ~WavefrontPool();
  WavefrontPool(const WavefrontPool&) = delete;
  WavefrontPool& operator=(const WavefrontPool&) = delete;
  unsigned threads() const;
  // dtw() computed one anti-diagonal of 64 x 64 tiles at a time, the tiles of each diagonal
  // split over the pool (the whole table is kept: n x m doubles).
  double dtw(const Sequence& query, const Sequence& reference, const DtwOptions& options = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// A labelled template database and the exact nearest-template search over it.
struct Template {
  std::string label;
  Sequence sequence;
};

struct SearchResult {
  std::size_t best = 0;                 // index of the nearest template (ties: the lower index)
  double distance = kInfinity;          // exact (+inf when none is within max_distance)
  std::vector<std::string> labels;      // every label, in first-appearance order
  // Nearest distance per label, same order: exact for every label within (1 + relevance) of
  // the best distance (and within max_distance); for the others a lower bound that is itself
  // beyond that window (such a class gets no weight in a distribution anyway).
  std::vector<double> class_distance;
  std::size_t dtw_evaluations = 0;      // how many full or abandoned DTW tables were filled
};

struct SearchOptions {
  DtwOptions dtw;
  bool use_lower_bounds = true;   // false = brute force: every distance exact (the reference)
  double relevance = 0.25;        // window above the best distance where class distances are exact
  // Distances above this need not be exact (e.g. a recogniser's reject threshold): when no
  // template is within it, nothing is found (distance +inf, best 0), and the search is much
  // cheaper for a segment that is no known gesture.
  double max_distance = kInfinity;
};

// A template database prepared once for many searches (frames transposed to one row per value,
// in double and in float, and per-class envelopes over normalised time): build it when the
// templates are loaded, not per query. nearest() may be called from several threads at once
// (not while assign() runs).
class TemplateIndex {
 public:
  TemplateIndex();
  explicit TemplateIndex(const std::vector<Template>& templates);
  ~TemplateIndex();
  TemplateIndex(TemplateIndex&&) noexcept;
  TemplateIndex& operator=(TemplateIndex&&) noexcept;
  // Rebuilds the index for other templates, reusing its memory (not while it is searched).
  void assign(const std::vector<Template>& templates);
  std::size_t size() const;
  const std::vector<std::string>& labels() const;  // first-appearance order, as in SearchResult
  SearchResult nearest(const Sequence& query, const SearchOptions& options = {}) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The same search over templates not prepared beforehand: rebuilds a TemplateIndex (kept per
// thread) on every call, which costs more than the search itself; hold a TemplateIndex instead.
SearchResult nearest(const Sequence& query, const std::vector<Template>& templates, const SearchOptions& options = {});

}  // namespace beckon::gesture
