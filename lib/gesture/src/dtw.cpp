#include "beckon/gesture/dtw.hpp"

#include <algorithm>
#include <barrier>
#include <bit>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <numeric>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// The frame distance of every variant: the squares summed in double in value order from 0, then
// the square root. row_distances() below computes the very same operations, a row at a time.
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

// The one cell expression every variant uses, so all give identical results. Costs are never
// NaN or negative zero, so the order of the minima does not change the value; this order keeps
// only one minimum and the addition on the left-to-right dependency chain of a row.
inline double cell(double d, double left, double diagonal, double up) {
  return d + std::min(left, std::min(diagonal, up));
}

// Relative margin when a sum of lower bounds is compared with a path cost summed in another
// order: each of the at most n + m additions on either side rounds by half an ulp.
double slack(std::size_t n, std::size_t m) {
  return 8.0 * static_cast<double>(n + m + 8) * std::numeric_limits<double>::epsilon();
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

// Sequences as the kernels read them: the query frame after frame, a reference one row per
// dimension (so a row of the table reads each dimension contiguously and the loops vectorise),
// both already in double. A reference row holds m values and kPad more (zeros), so the
// distances can be computed in pairs of cells (one SSE2 register) past the band's last cell.
constexpr std::size_t kPad = 1;
constexpr std::size_t padded_width(std::size_t w) { return (w + 1) / 2 * 2; }

struct QueryView {
  const double* v = nullptr;
  std::size_t n = 0, dims = 0;
  const double* frame(std::size_t i) const { return v + i * dims; }
};
struct RefView {
  const double* v = nullptr;
  std::size_t m = 0, dims = 0;
  std::size_t stride() const { return m + kPad; }
};
// The same reference in float, padded for four cells a register: only for lower bounds.
constexpr std::size_t kPadF = 3;
constexpr std::size_t padded_width_f(std::size_t w) { return (w + 3) / 4 * 4; }
struct RefViewF {
  const float* v = nullptr;
  std::size_t m = 0, dims = 0;
  std::size_t stride() const { return m + kPadF; }
};
// A reference in both forms (the query's float frames are the Sequence's own).
struct Ref {
  RefView d;
  RefViewF f;
};

void to_query(const Sequence& s, std::vector<double>& out) {
  out.assign(s.values().begin(), s.values().end());
}
// A reference in RefView's layout into d[0 .. dims * (m + kPad)) and, unless f is null, in
// RefViewF's into f[0 .. dims * (m + kPadF)).
void to_refs(const Sequence& s, double* d, float* f) {
  const std::size_t m = s.length(), dims = s.dims();
  const float* v = s.values().data();
  for (std::size_t k = 0; k < dims; ++k) {
    double* dk = d + k * (m + kPad);
    for (std::size_t j = 0; j < m; ++j) dk[j] = static_cast<double>(v[j * dims + k]);
    std::fill(dk + m, dk + m + kPad, 0.0);
    if (f == nullptr) continue;
    float* fk = f + k * (m + kPadF);
    for (std::size_t j = 0; j < m; ++j) fk[j] = v[j * dims + k];
    std::fill(fk + m, fk + m + kPadF, 0.0f);
  }
}
std::size_t ref_size(const Sequence& s) { return s.dims() * (s.length() + kPad); }
std::size_t ref_size_f(const Sequence& s) { return s.dims() * (s.length() + kPadF); }

// The band of every row of an n x m table; `ok` is false when some row has no cell (then there
// is no path).
struct BandRows {
  std::size_t n = 0;
  int band = 0;
  bool valid = false, ok = false;
  std::vector<std::size_t> lo, hi;
};

// Buffers reused by every call on a thread (no allocation once they have grown).
struct Workspace {
  std::vector<double> query, ref;
  std::vector<float> ref_f, query_f;
  std::vector<BandRows> bands;        // by reference length: the divisions of band_range once
  BandRows scratch_band;              // for references too long to keep
  std::vector<double> dist;           // one row's frame distances
  std::vector<double> row_a, row_b;   // table rows, one sentinel before column 0 and after m - 1
  std::vector<double> row_tail, col_tail;
  std::vector<float> col_min;
  // The search's own scratch.
  std::vector<double> group_bound, kim;
  std::vector<std::size_t> group_order, members, bins_of;
  std::vector<std::uint16_t> bins;
};
Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

// Squared d(i, j) for j in [lo, lo + padded_width(hi - lo + 1)) into out: frame_distance()'s
// operations in the same order (the sum of squares from 0, value after value), several cells
// at a time in registers; with kRoot, the square root too. A cell past hi is padding.
#if defined(__SSE2__)
// Cells x .. x + 2 kPairs - 1 (kPairs registers: independent additions hide their latency).
template <std::size_t kPairs, bool kRoot>
inline void distance_block(const double* __restrict qi, const double* __restrict base, std::size_t stride,
                           std::size_t dims, double* __restrict out) {
  __m128d a[kPairs];
  for (std::size_t p = 0; p < kPairs; ++p) a[p] = _mm_setzero_pd();
  for (std::size_t k = 0; k < dims; ++k) {
    const __m128d q = _mm_set1_pd(qi[k]);
    const double* rk = base + k * stride;
    for (std::size_t p = 0; p < kPairs; ++p) {
      const __m128d d = _mm_sub_pd(q, _mm_loadu_pd(rk + 2 * p));
      a[p] = _mm_add_pd(a[p], _mm_mul_pd(d, d));
    }
  }
  for (std::size_t p = 0; p < kPairs; ++p) {
    // std::sqrt does not vectorise (errno); sqrtpd is the same correctly rounded root.
    if constexpr (kRoot) a[p] = _mm_sqrt_pd(a[p]);
    _mm_storeu_pd(out + 2 * p, a[p]);
  }
}
#endif

template <bool kRoot>
void row_distances(const double* __restrict qi, const RefView& r, std::size_t lo, std::size_t hi,
                   double* __restrict out) {
  const std::size_t w = padded_width(hi - lo + 1), dims = r.dims, stride = r.stride();
  const double* __restrict base = r.v + lo;
  std::size_t x = 0;
#if defined(__SSE2__)
  for (; x + 8 <= w; x += 8) distance_block<4, kRoot>(qi, base + x, stride, dims, out + x);
  if (x + 4 <= w) distance_block<2, kRoot>(qi, base + x, stride, dims, out + x), x += 4;
  if (x + 2 <= w) distance_block<1, kRoot>(qi, base + x, stride, dims, out + x), x += 2;
#endif
  for (; x < w; ++x) {
    double sum = 0;
    for (std::size_t k = 0; k < dims; ++k) {
      const double d = qi[k] - base[k * stride + x];
      sum += d * d;
    }
    out[x] = kRoot ? std::sqrt(sum) : sum;
  }
}

// The first pass of dtw_pruned() in float, four cells a register, for lower bounds only: the
// smallest squared distance of row qi over the band's cells [lo, hi], and col[x] lowered to
// the squared distance of cell lo + x. Cells past hi (padding) take no part.
#if defined(__SSE2__)
template <std::size_t kQuads>
inline void minima_block_f(const float* __restrict qi, const float* __restrict base, std::size_t stride,
                           std::size_t dims, std::size_t valid, __m128& row, float* __restrict col) {
  __m128 a[kQuads];
  for (std::size_t p = 0; p < kQuads; ++p) a[p] = _mm_setzero_ps();
  for (std::size_t k = 0; k < dims; ++k) {
    const __m128 q = _mm_set1_ps(qi[k]);
    const float* rk = base + k * stride;
    for (std::size_t p = 0; p < kQuads; ++p) {
      const __m128 d = _mm_sub_ps(q, _mm_loadu_ps(rk + 4 * p));
      a[p] = _mm_add_ps(a[p], _mm_mul_ps(d, d));
    }
  }
  for (std::size_t p = 0; p < kQuads; ++p) {
    if (valid < 4 * (p + 1)) {  // the last, partial quad: padding lanes become +inf
      const std::size_t keep = valid - 4 * p;
      const __m128i lane = _mm_set_epi32(3, 2, 1, 0);
      const __m128 in = _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(keep)), lane));
      a[p] = _mm_or_ps(_mm_and_ps(in, a[p]), _mm_andnot_ps(in, _mm_set1_ps(std::numeric_limits<float>::infinity())));
    }
    row = _mm_min_ps(row, a[p]);
    _mm_storeu_ps(col + 4 * p, _mm_min_ps(_mm_loadu_ps(col + 4 * p), a[p]));
  }
}
#endif

float row_minima_f(const float* __restrict qi, const RefViewF& r, std::size_t lo, std::size_t hi,
                   float* __restrict col) {
  const std::size_t w = hi - lo + 1, dims = r.dims, stride = r.stride();
  const float* __restrict base = r.v + lo;
#if defined(__SSE2__)
  __m128 row = _mm_set1_ps(std::numeric_limits<float>::infinity());
  std::size_t x = 0;
  for (; x + 12 < w; x += 16) minima_block_f<4>(qi, base + x, stride, dims, w - x, row, col + x);
  if (x + 4 < w) minima_block_f<2>(qi, base + x, stride, dims, w - x, row, col + x), x += 8;
  if (x < w) minima_block_f<1>(qi, base + x, stride, dims, w - x, row, col + x);
  row = _mm_min_ps(row, _mm_movehl_ps(row, row));
  return _mm_cvtss_f32(_mm_min_ss(row, _mm_shuffle_ps(row, row, 1)));
#else
  float least = std::numeric_limits<float>::infinity();
  for (std::size_t x = 0; x < w; ++x) {
    float sum = 0;
    for (std::size_t k = 0; k < dims; ++k) {
      const float d = qi[k] - base[k * stride + x];
      sum += d * d;
    }
    least = std::min(least, sum);
    col[x] = std::min(col[x], sum);
  }
  return least;
#endif
}

// Frame distances no larger than the double ones from squared distances summed in float: the
// float sum of dims squares is within (1 + 2^-24)^(dims + 2) of the exact one, plus dims times
// half the smallest subnormal when squares underflow; an overflow to infinity says nothing (0).
void float_lower_roots(const float* squared, double* out, std::size_t count, std::size_t dims) {
  const double shrink = 1 - static_cast<double>(dims + 4) * 0x1p-23, tiny = static_cast<double>(dims) * 0x1p-149;
  const double largest = std::numeric_limits<float>::max();
  std::size_t x = 0;
#if defined(__SSE2__)
  const __m128d s = _mm_set1_pd(shrink), t = _mm_set1_pd(tiny), top = _mm_set1_pd(largest), zero = _mm_setzero_pd();
  for (; x + 2 <= count; x += 2) {
    const __m128d v = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(squared + x))));
    const __m128d finite = _mm_cmple_pd(v, top);
    const __m128d lowered = _mm_max_pd(_mm_sub_pd(_mm_mul_pd(v, s), t), zero);
    _mm_storeu_pd(out + x, _mm_and_pd(_mm_sqrt_pd(lowered), finite));
  }
#endif
  for (; x < count; ++x) {
    const double v = squared[x];
    out[x] = v <= largest ? std::sqrt(std::max(v * shrink - tiny, 0.0)) : 0.0;
  }
}
double float_lower_root(float squared, std::size_t dims) {
  double out = 0;
  float_lower_roots(&squared, &out, 1, dims);
  return out;
}

// The rows of an n x m band, kept per reference length for the next table of the same shape.
const BandRows& band_rows(std::size_t n, std::size_t m, int band, Workspace& ws) {
  constexpr std::size_t kKept = 4096;  // longer references are rare: recomputed each time
  if (m < kKept && ws.bands.size() <= m) ws.bands.resize(m + 1);
  BandRows& b = m < kKept ? ws.bands[m] : ws.scratch_band;
  if (b.valid && b.n == n && b.band == band && &b != &ws.scratch_band) return b;
  b.n = n;
  b.band = band;
  b.valid = true;
  b.ok = true;
  b.lo.resize(n);
  b.hi.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [lo, hi] = band_range(i, n, m, band);
    if (hi < lo || lo >= m) {
      b.ok = false;
      return b;
    }
    b.lo[i] = lo;
    b.hi[i] = hi;
  }
  return b;
}

// Two table rows of m cells plus a sentinel on each side; `prev` starts as the virtual row -1
// whose only finite cell, 0 before column 0, makes g(0, 0) = d(0, 0) + 0 through cell().
void start_rows(std::size_t m, Workspace& ws, double*& prev, double*& cur) {
  ws.row_a.assign(m + 2, kInfinity);
  ws.row_b.assign(m + 2, kInfinity);
  prev = ws.row_a.data() + 1;
  cur = ws.row_b.data() + 1;
  prev[-1] = 0;
}

// Full DTW, row by row: the row's frame distances first (vectorised), then the cells.
double dtw_full(const QueryView& q, const RefView& r, int band, Workspace& ws) {
  const std::size_t n = q.n, m = r.m;
  if (n == 0 || m == 0) return kInfinity;
  const BandRows& rows = band_rows(n, m, band, ws);
  if (!rows.ok) return kInfinity;
  ws.dist.resize(padded_width(m));
  double *prev = nullptr, *cur = nullptr;
  start_rows(m, ws, prev, cur);
  std::size_t prev_end = 0;  // cells of the previous row are valid up to here (+ a sentinel)
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = rows.lo[i], hi = rows.hi[i];
    double* d = ws.dist.data();
    row_distances<true>(q.frame(i), r, lo, hi, d);
    (cur + lo)[-1] = kInfinity;
    double left = kInfinity;
    std::size_t j = lo;
    const std::size_t end = std::min(hi, i == 0 ? 0 : prev_end + 1);
    for (; j <= end; ++j) cur[j] = left = cell(d[j - lo], left, (prev + j)[-1], prev[j]);
    // Past the previous row's last cell only the left neighbour feeds a cell.
    for (; j <= hi; ++j) cur[j] = left = d[j - lo] + left;
    cur[hi + 1] = kInfinity;
    if (i == 0) prev[-1] = kInfinity;  // the virtual start is used by row 0 only
    prev_end = hi;
    std::swap(prev, cur);
  }
  const double g = prev[m - 1];
  return std::isfinite(g) ? g / static_cast<double>(n + m) : kInfinity;
}

// How a bounded evaluation ended: the exact distance, or +inf and a lower bound above the limit.
struct Bounded {
  double distance = kInfinity;
  double lower = 0;  // a lower bound of the distance (valid whether or not it was abandoned)
};

// DTW that gives up once the distance is certain to exceed `limit`, in two passes. First every
// frame distance of the band, with each row's and each column's minimum: every warping path
// visits every row and every column, so their sums bound the cost from below (abandoned as soon
// as the rows seen so far exceed the limit). This pass only bounds, so it runs in float and
// without square roots (four cells a register; the root of a minimum is the minimum of the
// roots), each minimum then lowered by float_lower_root() below its double value; most tables
// end here. Then the cells in double, row by row, continued only while a cell's cost plus the
// minima of the rows after it (or of the columns after it) stays within the limit: a cell on a
// path of cost <= limit is never dropped, so the result is exact whenever it is within the
// limit (and any value is a real path's cost, never below the distance).
Bounded dtw_pruned(const QueryView& q, const float* qf, const Ref& r, int band, double limit, Workspace& ws) {
  const std::size_t n = q.n, m = r.d.m, dims = q.dims;
  Bounded out;
  const BandRows* shape = n == 0 || m == 0 ? nullptr : &band_rows(n, m, band, ws);
  if (shape == nullptr || !shape->ok) {
    out.lower = kInfinity;
    return out;
  }
  const BandRows& rows = *shape;
  const double scale = static_cast<double>(n + m);
  const double margin = slack(n, m);
  const double ub = limit * scale * (1 + margin);
  const auto lower = [&](double sum) { return sum * (1 - margin) / scale; };
  ws.row_tail.resize(n + 1);
  ws.col_min.assign(padded_width_f(m) + 4, std::numeric_limits<float>::infinity());
  ws.col_tail.resize(m + 1);
  double row_sum = 0;
  float* col_min = ws.col_min.data();
  double* row_min = ws.row_tail.data();
  // The rows' bound is checked every kCheck rows: a square root per row right before a test
  // would put its latency on every row.
  constexpr std::size_t kCheck = 4;
  float squared[kCheck];
  for (std::size_t i0 = 0; i0 < n; i0 += kCheck) {
    const std::size_t count = std::min(kCheck, n - i0);
    for (std::size_t c = 0; c < count; ++c) {
      const std::size_t i = i0 + c, lo = rows.lo[i];
      squared[c] = row_minima_f(qf + i * dims, r.f, lo, rows.hi[i], col_min + lo);
    }
    float_lower_roots(squared, row_min + i0, count, dims);
    for (std::size_t c = 0; c < count; ++c) row_sum += row_min[i0 + c];
    if (row_sum > ub) {
      out.lower = lower(row_sum);
      return out;
    }
  }
  ws.row_tail[n] = 0;
  for (std::size_t i = n; i-- > 0;) ws.row_tail[i] += ws.row_tail[i + 1];
  double* col_tail_w = ws.col_tail.data();
  float_lower_roots(col_min, col_tail_w, m, dims);
  col_tail_w[m] = 0;
  for (std::size_t j = m; j-- > 0;) col_tail_w[j] += col_tail_w[j + 1];
  out.lower = lower(std::max(ws.row_tail[0], ws.col_tail[0]));
  if (ws.col_tail[0] > ub) return out;

  ws.dist.resize(padded_width(m));
  double* d = ws.dist.data();
  double *prev = nullptr, *cur = nullptr;
  start_rows(m, ws, prev, cur);
  const double* col_tail = ws.col_tail.data();
  std::size_t live_lo = 0, live_hi = 0;  // live cells of the previous row
  std::size_t last = 0;                  // last cell computed in the current row
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = rows.lo[i], hi = rows.hi[i];
    const double rest = ws.row_tail[i + 1];
    const auto live = [&](double g, std::size_t j) { return g + std::max(rest, col_tail[j + 1]) <= ub; };
    // Cells before the previous row's first live cell have no live neighbour above.
    const std::size_t s = std::max(lo, live_lo);
    const std::size_t end = std::min(hi, i == 0 ? 0 : live_hi + 1);
    if (s > end) return out;
    row_distances<true>(q.frame(i), r.d, s, hi, d);
    (cur + s)[-1] = kInfinity;
    double left = kInfinity;
    std::size_t j = s;
    for (; j <= end; ++j) cur[j] = left = cell(d[j - s], left, (prev + j)[-1], prev[j]);
    for (; j <= hi && live(left, j - 1); ++j) cur[j] = left = d[j - s] + left;
    last = j - 1;
    cur[j] = kInfinity;
    if (i == 0) prev[-1] = kInfinity;
    std::size_t a = s, b = last + 1;
    while (a < b && !live(cur[a], a)) ++a;
    if (a == b) return out;  // no cell of this row can lead to a path within the limit
    while (!live(cur[b - 1], b - 1)) --b;
    live_lo = a;
    live_hi = b - 1;
    std::swap(prev, cur);
  }
  if (last != m - 1) return out;
  const double g = prev[m - 1];
  const double distance = g / scale;
  if (distance <= limit) out.distance = out.lower = distance;
  return out;
}


}  // namespace

bool in_band(std::size_t i, std::size_t j, std::size_t n, std::size_t m, int band) {
  const auto [lo, hi] = band_range(i, n, m, band);
  return j >= lo && j <= hi;
}

double dtw(const Sequence& query, const Sequence& reference, const DtwOptions& options) {
  check_pair(query, reference);
  Workspace& ws = workspace();
  to_query(query, ws.query);
  ws.ref.resize(ref_size(reference));
  to_refs(reference, ws.ref.data(), nullptr);
  return dtw_full({ws.query.data(), query.length(), query.dims()}, {ws.ref.data(), reference.length(), reference.dims()},
                  options.band, ws);
}

double dtw_bounded(const Sequence& query, const Sequence& reference, const DtwOptions& options, double limit) {
  check_pair(query, reference);
  Workspace& ws = workspace();
  to_query(query, ws.query);
  ws.ref.resize(ref_size(reference));
  ws.ref_f.resize(ref_size_f(reference));
  to_refs(reference, ws.ref.data(), ws.ref_f.data());
  const QueryView q{ws.query.data(), query.length(), query.dims()};
  const RefView r{ws.ref.data(), reference.length(), reference.dims()};
  if (limit == kInfinity) return dtw_full(q, r, options.band, ws);
  return dtw_pruned(q, query.values().data(), {r, {ws.ref_f.data(), reference.length(), reference.dims()}}, options.band,
                    limit, ws)
      .distance;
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

// Distance of one frame to a box, per value, with frame_distance()'s operations: a value inside
// contributes 0 and one outside no more than to any frame inside, so it never exceeds the
// distance to a frame in the box.
inline double box_distance(const double* v, const float* lo, const float* hi, std::size_t dims) {
  double d2 = 0;
  for (std::size_t k = 0; k < dims; ++k) {
    // At most one of the two differences is positive: the same value as the branches would give.
    const double out = std::max(static_cast<double>(lo[k]) - v[k], 0.0) + std::max(v[k] - static_cast<double>(hi[k]), 0.0);
    d2 += out * out;
  }
  return std::sqrt(d2);
}

}  // namespace

double lb_keogh(const Sequence& q, const Sequence& r, const DtwOptions& options) {
  check_pair(q, r);
  const std::size_t n = q.length(), m = r.length();
  if (n == 0 || m == 0) return kInfinity;
  // Every query frame meets at least one reference frame its band allows, at a cost of at least
  // its distance to those frames' bounding box.
  const Envelope e = envelope(r, n, options.band);
  if (e.low.empty()) return kInfinity;
  const std::size_t dims = q.dims();
  double sum = 0;
  std::vector<double> v(dims);
  for (std::size_t x = 0; x < n; ++x) {
    for (std::size_t k = 0; k < dims; ++k) v[k] = q.frame(x)[k];
    sum += box_distance(v.data(), e.low.data() + x * dims, e.high.data() + x * dims, dims);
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
  // Seed 000's anti-diagonal order, on tiles: cell (i, j) needs only (i, j-1), (i-1, j-1) and
  // (i-1, j), so the tiles of one anti-diagonal of tiles are independent. Synchronising once per
  // tile diagonal instead of once per cell diagonal keeps the threads busy.
  constexpr std::size_t kTile = 64;
  const std::size_t tiles_i = (n + kTile - 1) / kTile, tiles_j = (m + kTile - 1) / kTile;
  std::vector<double> g(n * m, kInfinity);
  // The frames as the row kernel reads them, shared read-only by the threads.
  std::vector<double> qd(q.values().begin(), q.values().end()), rd(ref_size(r));
  to_refs(r, rd.data(), nullptr);
  const RefView rv{rd.data(), m, r.dims()};
  const auto fill_tile = [&](std::size_t ti, std::size_t tj) {
    double d[kTile + 2];  // one tile row of frame distances (+ the kernel's padding)
    for (std::size_t i = ti * kTile; i < std::min(n, (ti + 1) * kTile); ++i) {
      const auto [lo, hi] = band_range(i, n, m, options.band);
      const std::size_t from = std::max(tj * kTile, lo), to = std::min({m - 1, (tj + 1) * kTile - 1, hi});
      if (from > to) continue;
      row_distances<true>(qd.data() + i * q.dims(), rv, from, to, d);
      for (std::size_t j = from; j <= to; ++j) {
        if (i == 0 && j == 0) {
          g[0] = d[0];
          continue;
        }
        const double left = j > 0 ? g[i * m + j - 1] : kInfinity;
        const double diagonal = (i > 0 && j > 0) ? g[(i - 1) * m + j - 1] : kInfinity;
        const double up = i > 0 ? g[(i - 1) * m + j] : kInfinity;
        g[i * m + j] = cell(d[j - from], left, diagonal, up);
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

namespace {

// Per-class envelopes over normalised time: frame j of a template of m frames falls in bin
// floor(j K / (m - 1)). Finer bins give tighter boxes; 64 is about one frame of a gesture.
constexpr std::size_t kBins = 64;
constexpr std::size_t kLevels = std::bit_width(kBins);  // sparse table: level l spans 2^l bins
// Classes are first ordered by their bound over every kSample-th query frame (cheap, and
// usually enough to rule out a class); the other frames are added only for a class that is
// reached and not already ruled out.
constexpr std::size_t kSample = 4;

}  // namespace

struct TemplateIndex::Impl {
  std::vector<std::string> labels;
  std::vector<std::size_t> class_of, length, offset;
  // Template t in RefView's layout from offset[t], and in RefViewF's from offset_f[t].
  std::vector<double> values;
  std::vector<float> values_f;
  std::vector<std::size_t> offset_f;
  std::size_t dims = 0;
  bool mixed_dims = false;
  // The non-empty templates of one class, and for every run of 2^l bins the per-value minimum
  // and maximum of their frames in it: a box that holds every frame the band can pair with a
  // query frame, for all of them at once. Values padded to `width` (a multiple of four) with
  // boxes that hold everything (low -inf, high +inf), so the padding adds no distance.
  struct Group {
    std::size_t cls = 0;
    std::vector<std::size_t> members;
    std::size_t min_length = 0, max_length = 0;
    std::vector<float> low, high;  // kLevels x kBins x width
  };
  std::vector<Group> groups;        // by class, kept across rebuilds (their tables too)
  std::vector<std::size_t> active;  // the classes with a non-empty template
  std::size_t width = 0;

  RefView ref(std::size_t t) const { return {values.data() + offset[t], length[t], dims}; }
  Ref both(std::size_t t) const { return {ref(t), {values_f.data() + offset_f[t], length[t], dims}}; }
  double value(std::size_t t, std::size_t j, std::size_t k) const { return values[offset[t] + k * (length[t] + kPad) + j]; }
  // frame_distance() between a query frame and template frame j.
  double distance(const double* q, std::size_t t, std::size_t j) const {
    double sum = 0;
    for (std::size_t k = 0; k < dims; ++k) {
      const double d = q[k] - value(t, j, k);
      sum += d * d;
    }
    return std::sqrt(sum);
  }
  void build(const std::vector<Template>& templates);
  void build_group(Group& g, const std::vector<Template>& templates) const;

  // The group bound over the query frames i with (i % kSample == 0) == sampled, stopped once
  // past `stop` (every term is a lower bound of its own, so any subset of frames is one too).
  // q: the query's frames in float, padded to `width` (zeros); bins: the first and last bin
  // of each query frame's window (bin_windows()).
  double group_sum(const Group& g, const std::uint16_t* bins, const float* q, std::size_t n, bool sampled,
                   double stop) const;
};

void TemplateIndex::Impl::build_group(Group& g, const std::vector<Template>& templates) const {
  const float inf = std::numeric_limits<float>::infinity();
  g.low.resize(kLevels * kBins * width);
  g.high.resize(kLevels * kBins * width);
  for (std::size_t b = 0; b < kBins; ++b) {
    std::fill_n(g.low.data() + b * width, dims, inf);  // empty so far
    std::fill_n(g.high.data() + b * width, dims, -inf);
    std::fill(g.low.data() + b * width + dims, g.low.data() + (b + 1) * width, -inf);  // padding
    std::fill(g.high.data() + b * width + dims, g.high.data() + (b + 1) * width, inf);
  }
  for (const std::size_t t : g.members) {
    const std::size_t m = length[t];
    const float* v = templates[t].sequence.values().data();
    std::size_t bin = 0;  // floor(j K / (m - 1)), capped at kBins - 1: stepped, not divided
    for (std::size_t j = 0; j < m; ++j) {
      while (m > 1 && bin + 1 < kBins && (bin + 1) * (m - 1) <= j * kBins) ++bin;
      float* lo = g.low.data() + bin * width;
      float* hi = g.high.data() + bin * width;
      const float* frame = v + j * dims;
      for (std::size_t k = 0; k < dims; ++k) {
        lo[k] = std::min(lo[k], frame[k]);
        hi[k] = std::max(hi[k], frame[k]);
      }
    }
  }
  for (std::size_t l = 1; l < kLevels; ++l) {
    const std::size_t half = std::size_t{1} << (l - 1);
    for (std::size_t b = 0; b + 2 * half <= kBins; ++b)
      for (std::size_t k = 0; k < width; ++k) {
        const std::size_t to = (l * kBins + b) * width + k, a = ((l - 1) * kBins + b) * width + k, c = a + half * width;
        g.low[to] = std::min(g.low[a], g.low[c]);
        g.high[to] = std::max(g.high[a], g.high[c]);
      }
  }
}

namespace {

// The window of bins of every query frame for a group whose shortest member has M + 1 frames:
// frame j of a template of m frames may meet query frame i iff |i/(n-1) - j/(m-1)| <=
// band / min(n-1, m-1) <= band / min(n-1, M), and its bin floor(j K / (m-1)) then lies in
// [floor(K (i/(n-1) - band/M')), floor(K (i/(n-1) + band/M'))] (M' = min(n-1, M)): in
// integers, floor(K (i M' -+ band (n-1)) / ((n-1) M')), stepped from frame to frame without
// dividing. Whole windows when the band does not restrict (band < 0, n or M + 1 below 2).
void bin_windows(std::size_t n, int band, std::size_t shortest, std::uint16_t* out) {
  constexpr auto K = static_cast<std::int64_t>(kBins);
  if (band < 0 || n <= 1 || shortest <= 1) {
    for (std::size_t i = 0; i < n; ++i) out[2 * i] = 0, out[2 * i + 1] = kBins - 1;
    return;
  }
  const auto M = static_cast<std::int64_t>(std::min(n - 1, shortest - 1)), N = static_cast<std::int64_t>(n - 1);
  const std::int64_t den = N * M, step = K * M, reach = K * static_cast<std::int64_t>(band) * N;
  // floor(num / den) kept as quotient and remainder while num grows by `step` per frame.
  struct Floor {
    std::int64_t q, r;
  };
  const auto start = [&](std::int64_t num) {
    Floor f{num / den, num % den};
    if (f.r < 0) f.r += den, --f.q;
    return f;
  };
  Floor from = start(-reach), to = start(reach);
  for (std::size_t i = 0; i < n; ++i) {
    out[2 * i] = static_cast<std::uint16_t>(std::clamp<std::int64_t>(from.q, 0, K - 1));
    out[2 * i + 1] = static_cast<std::uint16_t>(std::clamp<std::int64_t>(to.q, 0, K - 1));
    for (Floor* f : {&from, &to}) {
      f->r += step;
      f->q += f->r / den;
      f->r %= den;
    }
  }
}

// Squared distance of a frame to the union of two boxes in float (a value inside contributes 0,
// one outside its distance to the nearer side: never more than to a frame inside); width a
// multiple of four.
float box_distance_f(const float* __restrict v, const float* __restrict lo_a, const float* __restrict lo_b,
                     const float* __restrict hi_a, const float* __restrict hi_b, std::size_t width) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps();
  __m128 acc = zero;
  for (std::size_t k = 0; k < width; k += 4) {
    const __m128 x = _mm_loadu_ps(v + k);
    const __m128 lo = _mm_min_ps(_mm_loadu_ps(lo_a + k), _mm_loadu_ps(lo_b + k));
    const __m128 hi = _mm_max_ps(_mm_loadu_ps(hi_a + k), _mm_loadu_ps(hi_b + k));
    const __m128 out = _mm_add_ps(_mm_max_ps(_mm_sub_ps(lo, x), zero), _mm_max_ps(_mm_sub_ps(x, hi), zero));
    acc = _mm_add_ps(acc, _mm_mul_ps(out, out));
  }
  acc = _mm_add_ps(acc, _mm_movehl_ps(acc, acc));
  return _mm_cvtss_f32(_mm_add_ss(acc, _mm_shuffle_ps(acc, acc, 1)));
#else
  float sum = 0;
  for (std::size_t k = 0; k < width; ++k) {
    const float lo = std::min(lo_a[k], lo_b[k]), hi = std::max(hi_a[k], hi_b[k]);
    const float out = std::max(lo - v[k], 0.0f) + std::max(v[k] - hi, 0.0f);
    sum += out * out;
  }
  return sum;
#endif
}

}  // namespace

// Sum over query frames of the distance to the box of every member frame its band allows: at
// most the cost of any warping path to any member (each path meets every query frame). In
// float, each term lowered below its double value as in the first pass of dtw_pruned().
double TemplateIndex::Impl::group_sum(const Group& g, const std::uint16_t* bins, const float* q, std::size_t n,
                                      bool sampled, double stop) const {
  double sum = 0;
  for (std::size_t i = sampled ? 0 : 1; i < n && sum <= stop; ++i) {
    if (!sampled && i % kSample == 0) continue;
    const std::size_t b0 = bins[2 * i], b1 = bins[2 * i + 1];
    const std::size_t l = std::bit_width(b1 - b0 + 1) - 1, b2 = b1 + 1 - (std::size_t{1} << l);
    const std::size_t a = (l * kBins + b0) * width, b = (l * kBins + b2) * width;
    const float squared =
        box_distance_f(q + i * width, g.low.data() + a, g.low.data() + b, g.high.data() + a, g.high.data() + b, width);
    sum += float_lower_root(squared, dims);
    if (sampled) i += kSample - 1;
  }
  return sum;
}

TemplateIndex::TemplateIndex() : impl_(std::make_unique<Impl>()) {}
TemplateIndex::~TemplateIndex() = default;
TemplateIndex::TemplateIndex(TemplateIndex&&) noexcept = default;
TemplateIndex& TemplateIndex::operator=(TemplateIndex&&) noexcept = default;

namespace {
// What a moved-from index searches: nothing.
const TemplateIndex::Impl& empty_index() {
  static const TemplateIndex::Impl empty;
  return empty;
}
}  // namespace

TemplateIndex::TemplateIndex(const std::vector<Template>& templates) : impl_(std::make_unique<Impl>()) {
  impl_->build(templates);
}

void TemplateIndex::assign(const std::vector<Template>& templates) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->build(templates);
}

void TemplateIndex::Impl::build(const std::vector<Template>& templates) {
  const std::size_t count = templates.size();
  labels.clear();
  class_of.resize(count);
  length.resize(count);
  offset.resize(count);
  offset_f.resize(count);
  dims = 0;
  mixed_dims = false;
  bool seen = false;
  std::size_t total = 0, total_f = 0;
  for (std::size_t t = 0; t < count; ++t) {
    const Sequence& s = templates[t].sequence;
    const auto it = std::find(labels.begin(), labels.end(), templates[t].label);
    class_of[t] = static_cast<std::size_t>(it - labels.begin());
    if (it == labels.end()) labels.push_back(templates[t].label);
    length[t] = s.length();
    offset[t] = total;
    total += ref_size(s);
    offset_f[t] = total_f;
    total_f += ref_size_f(s);
    if (s.length() == 0) continue;
    if (seen && s.dims() != dims) mixed_dims = true;
    dims = s.dims();
    seen = true;
  }
  active.clear();
  if (mixed_dims) return;  // every search with a non-empty query refuses such a database
  // Resized, not cleared: a rebuild of the same size rewrites the same memory.
  values.resize(total);
  values_f.resize(total_f);
  for (std::size_t t = 0; t < count; ++t) to_refs(templates[t].sequence, values.data() + offset[t], values_f.data() + offset_f[t]);
  width = padded_width_f(dims);
  if (groups.size() < labels.size()) groups.resize(labels.size());
  for (std::size_t c = 0; c < labels.size(); ++c) {
    groups[c].cls = c;
    groups[c].members.clear();
    groups[c].min_length = groups[c].max_length = 0;
  }
  for (std::size_t t = 0; t < count; ++t) {
    if (length[t] == 0) continue;
    Group& g = groups[class_of[t]];
    g.min_length = g.members.empty() ? length[t] : std::min(g.min_length, length[t]);
    g.max_length = std::max(g.max_length, length[t]);
    g.members.push_back(t);
  }
  for (std::size_t c = 0; c < labels.size(); ++c)
    if (!groups[c].members.empty()) {
      active.push_back(c);
      build_group(groups[c], templates);
    }
}

std::size_t TemplateIndex::size() const { return (impl_ ? *impl_ : empty_index()).length.size(); }
const std::vector<std::string>& TemplateIndex::labels() const { return (impl_ ? *impl_ : empty_index()).labels; }

SearchResult TemplateIndex::nearest(const Sequence& query, const SearchOptions& options) const {
  const Impl& x = impl_ ? *impl_ : empty_index();
  const std::size_t count = x.length.size(), classes = x.labels.size(), n = query.length();
  const int band = options.dtw.band;
  SearchResult result;
  result.labels = x.labels;
  std::vector<double> exact(classes, kInfinity);           // best distance computed per class
  std::vector<std::size_t> exact_index(classes, count);
  std::vector<double> bound(classes, kInfinity);           // lowest bound of what was skipped
  const bool any = std::any_of(x.length.begin(), x.length.end(), [](std::size_t m) { return m > 0; });
  if (n > 0 && any && (x.mixed_dims || x.dims != query.dims()))
    throw DtwError("frames of " + std::to_string(query.dims()) + " values and a template's differ");
  Workspace& ws = workspace();
  to_query(query, ws.query);
  const QueryView q{ws.query.data(), n, query.dims()};
  const auto found = [&](std::size_t t, double d) {
    const std::size_t c = x.class_of[t];
    if (d == kInfinity) return;  // no path: never the nearest
    if (d < exact[c] || (d == exact[c] && t < exact_index[c])) exact[c] = d, exact_index[c] = t;
  };
  if (!options.use_lower_bounds) {
    for (std::size_t t = 0; t < count; ++t) {
      ++result.dtw_evaluations;
      if (n > 0 && x.length[t] > 0) found(t, dtw_full(q, x.ref(t), band, ws));
    }
  } else if (n > 0) {
    // Exact for the best and for every class within the relevance window: a template is skipped
    // only when a bound shows it is above both its class's best so far and the window over the
    // overall best so far (strictly, so ties are still decided by index).
    double overall = kInfinity;
    const double window = 1 + std::max(0.0, options.relevance);
    const auto limit_for = [&](std::size_t c) { return std::min({exact[c], overall * window, options.max_distance}); };
    // What is known of a skipped template or class: above the limit (a distance is a double, so
    // at least the next one), and above the bound that was computed.
    const auto skipped = [&](std::size_t c, double limit, double lower) {
      bound[c] = std::min(bound[c], std::max(std::nextafter(limit, kInfinity), lower));
    };
    // Classes by their envelope bound, most promising first, so the limits drop fast.
    const std::size_t groups = x.active.size();
    const auto group = [&](std::size_t gi) -> const Impl::Group& { return x.groups[x.active[gi]]; };
    std::vector<double>& group_bound = ws.group_bound;
    std::vector<std::size_t>& order = ws.group_order;
    group_bound.resize(groups);
    order.resize(groups);
    std::vector<float>& padded = ws.query_f;
    padded.assign(n * x.width, 0.0f);
    for (std::size_t i = 0; i < n; ++i) std::copy_n(query.values().data() + i * x.dims, x.dims, padded.data() + i * x.width);
    // Bin windows per shortest member length (groups often share one).
    std::vector<std::uint16_t>& bins = ws.bins;
    std::vector<std::size_t>& bins_of = ws.bins_of;
    bins.clear();
    bins_of.resize(groups);
    for (std::size_t gi = 0; gi < groups; ++gi) {
      const std::size_t shortest = group(gi).min_length;
      std::size_t from = bins.size();
      for (std::size_t other = 0; other < gi; ++other)
        if (group(other).min_length == shortest) from = bins_of[other];
      if (from == bins.size()) {
        bins.resize(bins.size() + 2 * n);
        bin_windows(n, band, shortest, bins.data() + from);
      }
      bins_of[gi] = from;
    }
    for (std::size_t gi = 0; gi < groups; ++gi) {
      group_bound[gi] = x.group_sum(group(gi), bins.data() + bins_of[gi], padded.data(), n, true, kInfinity);
      order[gi] = gi;
    }
    const auto normalised = [&](std::size_t gi) {
      const std::size_t m = group(gi).max_length;
      return group_bound[gi] * (1 - slack(n, m)) / static_cast<double>(n + m);
    };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const double na = normalised(a), nb = normalised(b);
      return na < nb || (na == nb && a < b);
    });
    std::vector<double>& kim = ws.kim;
    std::vector<std::size_t>& members = ws.members;
    for (const std::size_t gi : order) {
      const Impl::Group& g = group(gi);
      const std::size_t c = g.cls;
      {
        const double limit = limit_for(c);
        const std::size_t m = g.max_length;
        const double ub = limit * static_cast<double>(n + m) * (1 + slack(n, m));
        if (group_bound[gi] <= ub)
          group_bound[gi] += x.group_sum(g, bins.data() + bins_of[gi], padded.data(), n, false, ub - group_bound[gi]);
        if (group_bound[gi] > ub) {
          skipped(c, limit, normalised(gi));
          continue;
        }
      }
      // LB_Kim (first and last frames) of every member, visited in that order.
      kim.resize(count);
      members.assign(g.members.begin(), g.members.end());
      for (const std::size_t t : members) {
        const std::size_t m = x.length[t];
        double sum = x.distance(q.frame(0), t, 0);
        if (n > 1 || m > 1) sum += x.distance(q.frame(n - 1), t, m - 1);
        kim[t] = sum;
      }
      std::sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
        const double ka = kim[a] / static_cast<double>(n + x.length[a]), kb = kim[b] / static_cast<double>(n + x.length[b]);
        return ka < kb || (ka == kb && a < b);
      });
      for (const std::size_t t : members) {
        const std::size_t m = x.length[t];
        const double limit = limit_for(c);
        if (kim[t] > limit * static_cast<double>(n + m) * (1 + slack(n, m))) {
          skipped(c, limit, kim[t] * (1 - slack(n, m)) / static_cast<double>(n + m));
          continue;
        }
        ++result.dtw_evaluations;
        double d = kInfinity;
        if (limit == kInfinity) {
          d = dtw_full(q, x.ref(t), band, ws);
        } else {
          const Bounded b = dtw_pruned(q, query.values().data(), x.both(t), band, limit, ws);
          if (b.distance == kInfinity) {
            skipped(c, limit, b.lower);
            continue;
          }
          d = b.distance;
        }
        found(t, d);
        overall = std::min(overall, d);
      }
    }
  }
  result.class_distance.resize(classes);
  for (std::size_t c = 0; c < classes; ++c) {
    result.class_distance[c] = std::min(exact[c], bound[c]);
    if (exact[c] > options.max_distance) continue;  // (the full scan's)
    if (exact[c] < result.distance || (exact[c] == result.distance && exact_index[c] < result.best))
      result.distance = exact[c], result.best = exact_index[c];
  }
  return result;
}

SearchResult nearest(const Sequence& query, const std::vector<Template>& templates, const SearchOptions& options) {
  // Rebuilt in place on every call: a thread's index keeps its memory from one call to the next.
  thread_local TemplateIndex index;
  index.assign(templates);
  return index.nearest(query, options);
}

}  // namespace beckon::gesture
