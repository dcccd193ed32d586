#include "dtw.hpp"

#include <algorithm>
#include <barrier>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <numeric>
#include <thread>

namespace beckon::gesture {

Sequence::Sequence(std::size_t dims, std::vector<float> values) : dims_(dims), values_(std::move(values)) {
  if (dims_ == 0) throw DtwError("a sequence needs at least one value per frame");
  if (values_.size() % dims_ != 0)
    throw DtwError(std::to_string(values_.size()) + " values are not whole frames of " + std::to_string(dims_));
  for (std::size_t i = 0; i < values_.size(); ++i)
    if (!std::isfinite(values_[i]))
      throw DtwError("frame " + std::to_string(i / dims_) + " holds a non-finite value");
}

namespace {

double frame_distance(std::span<const float> a, std::span<const float> b) {
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
    sum += d * d;
  }
  return std::sqrt(sum);
}

void check_pair(const Sequence& a, const Sequence& b) {
  if (a.dims() != b.dims() && a.length() > 0 && b.length() > 0)
    throw DtwError("frames of " + std::to_string(a.dims()) + " and " + std::to_string(b.dims()) + " values differ");
}

// The one cell expression every variant uses, so all give identical results.
inline double cell(double d, double left, double diagonal, double up) {
  return d + std::min(std::min(left, diagonal), up);
}

// Allowed reference frames [lo, hi] for query frame i (the band is monotone in i).
std::pair<std::size_t, std::size_t> band_range(std::size_t i, std::size_t n, std::size_t m, int band) {
  if (band < 0 || n <= 1 || m <= 1) return {0, m - 1};
  // |i (m-1) - j (n-1)| <= band L  <=>  j in [(i (m-1) - band L) / (n-1), (i (m-1) + band L) / (n-1)]
  const auto L = static_cast<std::int64_t>(std::max(n - 1, m - 1));
  const auto num = static_cast<std::int64_t>(i) * static_cast<std::int64_t>(m - 1);
  const auto den = static_cast<std::int64_t>(n - 1);
  const std::int64_t lo_num = num - band * L, hi_num = num + band * L;
  const std::int64_t lo = lo_num <= 0 ? 0 : (lo_num + den - 1) / den;
  const std::int64_t hi = std::min<std::int64_t>(static_cast<std::int64_t>(m - 1), hi_num / den);
  return {static_cast<std::size_t>(lo), static_cast<std::size_t>(std::max<std::int64_t>(hi, lo - 1))};
}

double fill_rows(const Sequence& q, const Sequence& r, const DtwOptions& options, double limit) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length();
  if (n == 0 || m == 0) return kInfinity;
  const double scale = static_cast<double>(n + m);
  std::vector<double> prev(m, kInfinity), cur(m, kInfinity);
  for (std::size_t i = 0; i < n; ++i) {
    std::fill(cur.begin(), cur.end(), kInfinity);
    const auto [lo, hi] = band_range(i, n, m, options.band);
    double row_min = kInfinity;
    for (std::size_t j = lo; j <= hi && j < m; ++j) {
      const double d = frame_distance(q.frame(i), r.frame(j));
      double g;
      if (i == 0 && j == 0) g = d;
      else g = cell(d, j > 0 ? cur[j - 1] : kInfinity, (i > 0 && j > 0) ? prev[j - 1] : kInfinity,
                    i > 0 ? prev[j] : kInfinity);
      cur[j] = g;
      row_min = std::min(row_min, g);
    }
    // Costs are never negative, so every path through a later cell costs at least this row's
    // minimum. Compared after the same division as the result, so a tie is never abandoned.
    if (row_min / scale > limit) return kInfinity;
    std::swap(prev, cur);
  }
  const double g = prev[m - 1];
  return std::isfinite(g) ? g / scale : kInfinity;
}

}  // namespace

bool in_band(std::size_t i, std::size_t j, std::size_t n, std::size_t m, int band) {
  const auto [lo, hi] = band_range(i, n, m, band);
  return j >= lo && j <= hi;
}

double dtw(const Sequence& query, const Sequence& reference, const DtwOptions& options) {
  return fill_rows(query, reference, options, kInfinity);
}

double dtw_bounded(const Sequence& query, const Sequence& reference, const DtwOptions& options, double limit) {
  return fill_rows(query, reference, options, limit);
}

double lb_kim(const Sequence& q, const Sequence& r) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length();
  if (n == 0 || m == 0) return kInfinity;
  double sum = frame_distance(q.frame(0), r.frame(0));
  if (n > 1 || m > 1) sum += frame_distance(q.frame(n - 1), r.frame(m - 1));  // a different cell
  return sum / static_cast<double>(n + m);
}

namespace {

// For every frame x of a sequence of `other_length` frames, the per-value minimum and maximum of
// the frames of `s` that the band lets x meet (the band is symmetric, and its windows only move
// forward, so monotone deques give them in O(other_length + s.length()) per value).
// Empty when some frame meets none (then there is no path at all).
struct Envelope {
  std::vector<float> low, high;  // other_length x dims
};

Envelope envelope(const Sequence& s, std::size_t other_length, int band) {
  const std::size_t len = s.length(), dims = s.dims();
  Envelope e;
  e.low.resize(other_length * dims);
  e.high.resize(other_length * dims);
  // Monotone queues of frame indices in plain vectors (a head index instead of pop_front):
  // each index enters and leaves once.
  std::vector<std::size_t> mins(len), maxs(len);
  for (std::size_t k = 0; k < dims; ++k) {
    std::size_t min_head = 0, min_tail = 0, max_head = 0, max_tail = 0, next = 0;
    const auto value = [&](std::size_t f) { return s.frame(f)[k]; };
    for (std::size_t x = 0; x < other_length; ++x) {
      const auto [lo, hi] = band_range(x, other_length, len, band);
      for (; next <= hi && next < len; ++next) {
        const float v = value(next);
        while (min_tail > min_head && value(mins[min_tail - 1]) >= v) --min_tail;
        while (max_tail > max_head && value(maxs[max_tail - 1]) <= v) --max_tail;
        mins[min_tail++] = next;
        maxs[max_tail++] = next;
      }
      while (min_head < min_tail && mins[min_head] < lo) ++min_head;
      while (max_head < max_tail && maxs[max_head] < lo) ++max_head;
      if (min_head == min_tail) return {};
      e.low[x * dims + k] = value(mins[min_head]);
      e.high[x * dims + k] = value(maxs[max_head]);
    }
  }
  return e;
}

// Sum over the frames of `s` of their distance to the envelope's box, normalised by n + m;
// stops early (returning what it has, already above) once past `limit`.
double envelope_bound(const Sequence& s, const Envelope& e, double scale, double limit) {
  if (e.low.empty()) return kInfinity;
  const std::size_t dims = s.dims();
  double sum = 0;
  for (std::size_t x = 0; x < s.length(); ++x) {
    double d2 = 0;
    const float* v = s.frame(x).data();
    const float* lo = e.low.data() + x * dims;
    const float* hi = e.high.data() + x * dims;
    for (std::size_t k = 0; k < dims; ++k) {
      const double out = v[k] < lo[k] ? static_cast<double>(lo[k]) - v[k] : (v[k] > hi[k] ? static_cast<double>(v[k]) - hi[k] : 0.0);
      d2 += out * out;
    }
    sum += std::sqrt(d2);
    if (sum / scale > limit) break;
  }
  return sum / scale;
}

}  // namespace

double lb_keogh(const Sequence& q, const Sequence& r, const DtwOptions& options) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length();
  if (n == 0 || m == 0) return kInfinity;
  // Every query frame meets at least one reference frame its band allows, at a cost of at least
  // its distance to those frames' bounding box.
  return envelope_bound(q, envelope(r, n, options.band), static_cast<double>(n + m), kInfinity);
}

// --- wavefront -------------------------------------------------------------------------------

struct WavefrontPool::Impl {
  unsigned threads = 1;
  std::vector<std::jthread> workers;
  std::mutex mutex;
  std::condition_variable wake;
  std::uint64_t generation = 0;
  bool stopping = false;
  std::function<void(unsigned)> job;  // run by every participant (0 = the caller)
  unsigned finished = 0;
  std::condition_variable done;

  void run(const std::function<void(unsigned)>& work) {
    {
      const std::lock_guard lock(mutex);
      job = work;
      finished = 0;
      ++generation;
    }
    wake.notify_all();
    work(0);
    std::unique_lock lock(mutex);
    done.wait(lock, [&] { return finished == threads - 1; });
  }

  void worker(unsigned id) {
    std::uint64_t seen = 0;
    while (true) {
      std::function<void(unsigned)> work;
      {
        std::unique_lock lock(mutex);
        wake.wait(lock, [&] { return stopping || generation != seen; });
        if (stopping) return;
        seen = generation;
        work = job;
      }
      work(id);
      {
        const std::lock_guard lock(mutex);
        ++finished;
      }
      done.notify_one();
    }
  }
};

WavefrontPool::WavefrontPool(unsigned threads) : impl_(std::make_unique<Impl>()) {
  impl_->threads = std::max(1u, threads);
  for (unsigned id = 1; id < impl_->threads; ++id) impl_->workers.emplace_back([this, id] { impl_->worker(id); });
}

WavefrontPool::~WavefrontPool() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  impl_->workers.clear();  // joins
}

unsigned WavefrontPool::threads() const { return impl_->threads; }

double WavefrontPool::dtw(const Sequence& q, const Sequence& r, const DtwOptions& options) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length();
  if (n == 0 || m == 0) return kInfinity;
  // Seed 000's anti-diagonal order, on tiles: cell (i, j) needs only (i, j-1), (i-1, j-1) and
  // (i-1, j), so the tiles of one anti-diagonal of tiles are independent. Synchronising once per
  // tile diagonal instead of once per cell diagonal keeps the threads busy.
  constexpr std::size_t kTile = 64;
  const std::size_t tiles_i = (n + kTile - 1) / kTile, tiles_j = (m + kTile - 1) / kTile;
  std::vector<double> g(n * m, kInfinity);
  const auto fill_tile = [&](std::size_t ti, std::size_t tj) {
    for (std::size_t i = ti * kTile; i < std::min(n, (ti + 1) * kTile); ++i) {
      const auto [lo, hi] = band_range(i, n, m, options.band);
      for (std::size_t j = std::max(tj * kTile, lo); j < std::min(m, (tj + 1) * kTile) && j <= hi; ++j) {
        const double d = frame_distance(q.frame(i), r.frame(j));
        if (i == 0 && j == 0) {
          g[0] = d;
          continue;
        }
        const double left = j > 0 ? g[i * m + j - 1] : kInfinity;
        const double diagonal = (i > 0 && j > 0) ? g[(i - 1) * m + j - 1] : kInfinity;
        const double up = i > 0 ? g[(i - 1) * m + j] : kInfinity;
        g[i * m + j] = cell(d, left, diagonal, up);
      }
    }
  };
  const std::size_t diagonals = tiles_i + tiles_j - 1;
  std::size_t k = 0;
  const unsigned parts = impl_->threads;
  std::barrier sync(static_cast<std::ptrdiff_t>(parts), [&]() noexcept { ++k; });
  impl_->run([&](unsigned part) {
    while (k < diagonals) {
      const std::size_t ti_lo = k >= tiles_j ? k - tiles_j + 1 : 0, ti_hi = std::min(tiles_i - 1, k);
      for (std::size_t ti = ti_lo + part; ti <= ti_hi; ti += parts) fill_tile(ti, k - ti);
      sync.arrive_and_wait();
    }
  });
  const double last = g[n * m - 1];
  return std::isfinite(last) ? last / static_cast<double>(n + m) : kInfinity;
}

// --- search ------------------------------------------------------------------------------------

SearchResult nearest(const Sequence& query, const std::vector<Template>& templates, const SearchOptions& options) {
  SearchResult result;
  std::vector<std::size_t> class_of(templates.size());
  for (std::size_t t = 0; t < templates.size(); ++t) {
    const auto it = std::find(result.labels.begin(), result.labels.end(), templates[t].label);
    class_of[t] = static_cast<std::size_t>(it - result.labels.begin());
    if (it == result.labels.end()) result.labels.push_back(templates[t].label);
  }
  const std::size_t classes = result.labels.size();
  std::vector<double> exact(classes, kInfinity);           // best distance computed per class
  std::vector<std::size_t> exact_index(classes, templates.size());
  std::vector<double> bound(classes, kInfinity);           // lowest bound of what was skipped
  if (!options.use_lower_bounds) {
    for (std::size_t t = 0; t < templates.size(); ++t) {
      ++result.dtw_evaluations;
      const double d = dtw(query, templates[t].sequence, options.dtw);
      if (d < exact[class_of[t]]) exact[class_of[t]] = d, exact_index[class_of[t]] = t;
    }
  } else {
    // Exact for the best and for every class within the relevance window: a template is skipped
    // only when a bound shows it is above both its class's best so far and the window over the
    // overall best so far (strictly, so ties are still decided by index).
    double overall = kInfinity;
    const double window = 1 + std::max(0.0, options.relevance);
    const auto limit_for = [&](std::size_t c) { return std::min(exact[c], overall * window); };
    const auto skip = [&](std::size_t t, double lower) {
      const std::size_t c = class_of[t];
      if (!(lower > limit_for(c))) return false;
      bound[c] = std::min(bound[c], lower);  // what we know of the skipped one
      return true;
    };
    std::vector<double> kim(templates.size());
    for (std::size_t t = 0; t < templates.size(); ++t) kim[t] = lb_kim(query, templates[t].sequence);
    std::vector<std::size_t> order(templates.size());
    std::iota(order.begin(), order.end(), 0);
    // Most promising first, so the bests drop fast and prune the rest.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return kim[a] < kim[b]; });
    // The query's envelope against each template length, built once per length: LB_Keogh with
    // the roles swapped (every template frame meets a query frame its band allows) then costs
    // one pass over the template.
    std::map<std::size_t, Envelope> query_envelopes;
    const std::size_t n = query.length();
    for (const std::size_t t : order) {
      const Sequence& r = templates[t].sequence;
      const std::size_t c = class_of[t];
      check_pair(query, r);
      if (skip(t, kim[t])) continue;
      if (n > 0 && r.length() > 0) {
        auto it = query_envelopes.find(r.length());
        if (it == query_envelopes.end())
          it = query_envelopes.emplace(r.length(), envelope(query, r.length(), options.dtw.band)).first;
        const double keogh = envelope_bound(r, it->second, static_cast<double>(n + r.length()), limit_for(c));
        if (skip(t, std::max(kim[t], keogh))) continue;
      }
      ++result.dtw_evaluations;
      const double limit = limit_for(c);
      const double d = dtw_bounded(query, r, options.dtw, limit);
      if (d == kInfinity && limit < kInfinity) {
        bound[c] = std::min(bound[c], limit);  // abandoned: its distance exceeds the limit
        continue;
      }
      if (d < exact[c] || (d == exact[c] && t < exact_index[c])) exact[c] = d, exact_index[c] = t;
      overall = std::min(overall, d);
    }
  }
  result.class_distance.resize(classes);
  for (std::size_t c = 0; c < classes; ++c) {
    result.class_distance[c] = std::min(exact[c], bound[c]);
    if (exact[c] < result.distance || (exact[c] == result.distance && exact_index[c] < result.best))
      result.distance = exact[c], result.best = exact_index[c];
  }
  return result;
}

}  // namespace beckon::gesture
