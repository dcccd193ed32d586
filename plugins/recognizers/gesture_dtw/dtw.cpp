#include "dtw.hpp"

#include <algorithm>
#include <barrier>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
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
inline double cell(double d, double left, double diagonal, double up) { return d + std::min({left, diagonal, up}); }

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

double lb_keogh(const Sequence& q, const Sequence& r, const DtwOptions& options) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length(), dims = q.dims();
  if (n == 0 || m == 0) return kInfinity;
  // Every query frame is matched to at least one reference frame its band allows, at a cost of
  // at least its distance to those frames' bounding box. The windows only move forward, so
  // monotone deques give each window's minimum and maximum in O(n + m) per value.
  double sum = 0;
  std::vector<double> low(n * dims), high(n * dims);
  for (std::size_t k = 0; k < dims; ++k) {
    std::deque<std::size_t> mins, maxs;
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [lo, hi] = band_range(i, n, m, options.band);
      for (; next <= hi && next < m; ++next) {
        const float v = r.frame(next)[k];
        while (!mins.empty() && r.frame(mins.back())[k] >= v) mins.pop_back();
        while (!maxs.empty() && r.frame(maxs.back())[k] <= v) maxs.pop_back();
        mins.push_back(next);
        maxs.push_back(next);
      }
      while (!mins.empty() && mins.front() < lo) mins.pop_front();
      while (!maxs.empty() && maxs.front() < lo) maxs.pop_front();
      if (mins.empty()) return kInfinity;  // no allowed cell in this row: no path at all
      low[i * dims + k] = r.frame(mins.front())[k];
      high[i * dims + k] = r.frame(maxs.front())[k];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (std::size_t k = 0; k < dims; ++k) {
      const double v = q.frame(i)[k];
      const double out = v < low[i * dims + k] ? low[i * dims + k] - v : (v > high[i * dims + k] ? v - high[i * dims + k] : 0);
      s += out * out;
    }
    sum += std::sqrt(s);
  }
  return sum / static_cast<double>(n + m);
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
  // Three anti-diagonals indexed by the query frame i: k-2, k-1 and k (cells i + j = k).
  std::vector<double> d2(n, kInfinity), d1(n, kInfinity), d0(n, kInfinity);
  double* before = d2.data();
  double* last = d1.data();
  double* now = d0.data();
  const std::size_t diagonals = n + m - 1;
  std::size_t k = 0;
  const unsigned parts = impl_->threads;
  auto rotate = [&]() noexcept {
    double* oldest = before;
    before = last;
    last = now;
    now = oldest;
    ++k;
  };
  std::barrier sync(static_cast<std::ptrdiff_t>(parts), rotate);
  impl_->run([&](unsigned part) {
    while (k < diagonals) {
      const std::size_t k_now = k;
      const std::size_t i_lo = k_now >= m ? k_now - m + 1 : 0, i_hi = std::min(n - 1, k_now);
      const std::size_t count = i_hi - i_lo + 1;
      const std::size_t from = i_lo + count * part / parts, to = i_lo + count * (part + 1) / parts;
      for (std::size_t i = from; i < to; ++i) {
        const std::size_t j = k_now - i;
        if (!in_band(i, j, n, m, options.band)) {
          now[i] = kInfinity;
          continue;
        }
        const double d = frame_distance(q.frame(i), r.frame(j));
        if (i == 0 && j == 0) {
          now[i] = d;
          continue;
        }
        const double left = j > 0 ? last[i] : kInfinity;               // (i, j-1): diagonal k-1
        const double diagonal = (i > 0 && j > 0) ? before[i - 1] : kInfinity;  // (i-1, j-1): k-2
        const double up = i > 0 ? last[i - 1] : kInfinity;             // (i-1, j): k-1
        now[i] = cell(d, left, diagonal, up);
      }
      // Cells of this diagonal outside [i_lo, i_hi] are never read for it: the next diagonal
      // reads only indices its own cells' neighbours have, all inside the previous ranges.
      sync.arrive_and_wait();
    }
  });
  const double g = last[n - 1];  // after the final rotation the last diagonal is `last`
  return std::isfinite(g) ? g / static_cast<double>(n + m) : kInfinity;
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
  result.class_distance.assign(result.labels.size(), kInfinity);
  std::vector<std::size_t> class_best(result.labels.size(), templates.size());

  std::vector<double> bound(templates.size(), 0.0);
  std::vector<std::size_t> order(templates.size());
  std::iota(order.begin(), order.end(), 0);
  if (options.use_lower_bounds) {
    for (std::size_t t = 0; t < templates.size(); ++t) {
      const double kim = lb_kim(query, templates[t].sequence);
      bound[t] = std::max(kim, lb_keogh(query, templates[t].sequence, options.dtw));
    }
    // Most promising first, so the per-class bests drop fast and prune the rest.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bound[a] < bound[b]; });
  }
  for (const std::size_t t : order) {
    const std::size_t c = class_of[t];
    double& best = result.class_distance[c];
    // Exact: skip only what cannot beat (or tie with a lower index) the class's best so far.
    if (options.use_lower_bounds && (bound[t] > best || (bound[t] == best && t > class_best[c]))) continue;
    ++result.dtw_evaluations;
    const double d = options.use_lower_bounds ? dtw_bounded(query, templates[t].sequence, options.dtw, best)
                                              : dtw(query, templates[t].sequence, options.dtw);
    if (d < best || (d == best && t < class_best[c])) {
      best = d;
      class_best[c] = t;
    }
  }
  for (std::size_t c = 0; c < result.labels.size(); ++c)
    if (result.class_distance[c] < result.distance ||
        (result.class_distance[c] == result.distance && class_best[c] < result.best)) {
      result.distance = result.class_distance[c];
      result.best = class_best[c];
    }
  return result;
}

}  // namespace beckon::gesture
