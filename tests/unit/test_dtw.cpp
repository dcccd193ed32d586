// The DTW library (plugins/recognizers/gesture_dtw): every variant against a brute-force
// reference written here from seed 000's recurrence, on random sequences; lower bounds never
// above the distance; the exact search equal to a full scan; bad input refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dtw.hpp"

namespace beckon::gesture {
namespace {

// g(1,1) = d(1,1); g(i,j) = d(i,j) + min(g(i,j-1), g(i-1,j-1), g(i-1,j)); D = g(n,m) / (n+m),
// over the whole table with cells outside the band at infinity.
double reference_dtw(const Sequence& a, const Sequence& b, int band) {
  const std::size_t n = a.length(), m = b.length();
  std::vector<std::vector<double>> g(n, std::vector<double>(m, kInfinity));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      if (!in_band(i, j, n, m, band)) continue;
      double d = 0;
      for (std::size_t k = 0; k < a.dims(); ++k) {
        const double x = static_cast<double>(a.frame(i)[k]) - static_cast<double>(b.frame(j)[k]);
        d += x * x;
      }
      d = std::sqrt(d);
      if (i == 0 && j == 0) {
        g[i][j] = d;
        continue;
      }
      const double left = j > 0 ? g[i][j - 1] : kInfinity;
      const double diag = i > 0 && j > 0 ? g[i - 1][j - 1] : kInfinity;
      const double up = i > 0 ? g[i - 1][j] : kInfinity;
      g[i][j] = d + std::min({left, diag, up});
    }
  return std::isfinite(g[n - 1][m - 1]) ? g[n - 1][m - 1] / static_cast<double>(n + m) : kInfinity;
}

// A smooth random trajectory (a random walk), like a hand path.
Sequence walk(std::mt19937& rng, std::size_t length, std::size_t dims, float step = 0.1f) {
  std::normal_distribution<float> g(0, step);
  std::vector<float> v(length * dims);
  for (std::size_t k = 0; k < dims; ++k) {
    float x = g(rng) * 10;
    for (std::size_t i = 0; i < length; ++i) v[i * dims + k] = x += g(rng);
  }
  return Sequence(dims, std::move(v));
}

TEST(Dtw, EveryVariantEqualsTheReference) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::size_t> len(1, 70);
  WavefrontPool pool2(2), pool3(3);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t dims = 1 + trial % 6;
    const Sequence a = walk(rng, len(rng), dims), b = walk(rng, len(rng), dims);
    for (const int band : {-1, 1, 3, 10}) {
      const double want = reference_dtw(a, b, band);
      const DtwOptions o{band};
      EXPECT_EQ(dtw(a, b, o), want) << trial << " band " << band;
      EXPECT_EQ(dtw_bounded(a, b, o, kInfinity), want);
      EXPECT_EQ(pool2.dtw(a, b, o), want) << trial << " band " << band;
      EXPECT_EQ(pool3.dtw(a, b, o), want) << trial << " band " << band;
      if (std::isfinite(want)) {
        EXPECT_EQ(dtw_bounded(a, b, o, want), want) << "not abandoned at its own distance";
        // Below its distance: either abandoned or the exact distance, never anything else.
        const double abandoned = dtw_bounded(a, b, o, want * 0.5);
        EXPECT_TRUE(abandoned == kInfinity || abandoned == want) << abandoned;
        EXPECT_LE(lb_kim(a, b), want * (1 + 1e-12));
        EXPECT_LE(lb_keogh(a, b, o), want * (1 + 1e-12)) << trial << " band " << band;
      }
    }
  }
}

TEST(Dtw, LongSequencesOnTheWavefrontPoolAreIdentical) {
  std::mt19937 rng(2);
  WavefrontPool pool(4);
  const Sequence a = walk(rng, 1500, 6), b = walk(rng, 1200, 6);
  EXPECT_EQ(pool.dtw(a, b), dtw(a, b));
  EXPECT_EQ(pool.dtw(a, b, {50}), dtw(a, b, {50}));
}

TEST(Dtw, KnownValues) {
  const Sequence a(1, {0, 1, 2}), b(1, {0, 1, 1, 2});
  EXPECT_DOUBLE_EQ(dtw(a, b), 0.0);  // a warps onto b exactly
  const Sequence c(1, {0, 0, 0}), d(1, {1, 1, 1});
  EXPECT_DOUBLE_EQ(dtw(c, d), 3.0 / 6.0);  // three diagonal steps of 1, over n + m = 6
  EXPECT_EQ(dtw(Sequence(), Sequence()), kInfinity);
}

TEST(DtwSearch, ExactSearchEqualsTheFullScan) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Template> db;
    for (int t = 0; t < 120; ++t)
      db.push_back({"class" + std::to_string(t % 7), walk(rng, 30 + static_cast<std::size_t>(t % 40), 4)});
    const Sequence q = walk(rng, 50, 4);
    for (const int band : {-1, 8}) {
      const SearchResult fast = nearest(q, db, {{band}, true});
      const SearchResult full = nearest(q, db, {{band}, false});
      EXPECT_EQ(fast.best, full.best) << trial;
      EXPECT_EQ(fast.distance, full.distance);
      EXPECT_EQ(fast.labels, full.labels);
      // Exact inside the relevance window; outside it a lower bound that stays outside.
      const double window = full.distance * 1.25;
      for (std::size_t c = 0; c < full.labels.size(); ++c) {
        if (full.class_distance[c] <= window) {
          EXPECT_EQ(fast.class_distance[c], full.class_distance[c]) << trial << " class " << c;
        } else {
          EXPECT_LE(fast.class_distance[c], full.class_distance[c]) << trial << " class " << c;
          EXPECT_GE(fast.class_distance[c], window) << trial << " class " << c;
        }
      }
      EXPECT_EQ(full.dtw_evaluations, db.size());
      EXPECT_LE(fast.dtw_evaluations, full.dtw_evaluations);
    }
  }
}

TEST(DtwSearch, TiesGoToTheLowerIndex) {
  const Sequence s(2, {0, 0, 1, 1, 2, 2});
  const std::vector<Template> db = {{"b", Sequence(2, {5, 5})}, {"a", s}, {"c", s}};
  const SearchResult r = nearest(s, db);
  EXPECT_EQ(r.best, 1u);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_EQ(r.labels, (std::vector<std::string>{"b", "a", "c"}));
}

TEST(Dtw, BadInputIsRefused) {
  EXPECT_THROW(Sequence(0, {}), DtwError);
  EXPECT_THROW(Sequence(3, {1, 2}), DtwError);
  EXPECT_THROW(Sequence(1, {1, NAN}), DtwError);
  EXPECT_THROW(Sequence(1, {INFINITY}), DtwError);
  EXPECT_THROW(dtw(Sequence(1, {1}), Sequence(2, {1, 2})), DtwError);
}

}  // namespace
}  // namespace beckon::gesture
