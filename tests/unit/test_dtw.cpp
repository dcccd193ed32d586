// The DTW library (plugins/recognizers/gesture_dtw): every variant against a brute-force
// reference written here from seed 000's recurrence, on random sequences; lower bounds never
// above the distance; the exact search (free function and prepared TemplateIndex) equal to a
// full scan, class distances included; bad input refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "beckon/gesture/dtw.hpp"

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

// The exact search against the full scan of the same index: the nearest template and its
// distance identical, every class distance within (1 + relevance) of the best (and within
// max_distance) identical, the others lower bounds strictly beyond that window.
void expect_same_answer(const SearchResult& fast, const SearchResult& full, double relevance, const std::string& where,
                        double max_distance = kInfinity) {
  EXPECT_EQ(fast.best, full.best) << where;
  EXPECT_EQ(fast.distance, full.distance) << where;
  EXPECT_EQ(fast.labels, full.labels) << where;
  ASSERT_EQ(fast.class_distance.size(), full.class_distance.size()) << where;
  const double window = std::min(full.distance * (1 + relevance), max_distance);
  for (std::size_t c = 0; c < full.labels.size(); ++c) {
    if (full.class_distance[c] <= window) {
      EXPECT_EQ(fast.class_distance[c], full.class_distance[c]) << where << " class " << c;
    } else {
      EXPECT_LE(fast.class_distance[c], full.class_distance[c]) << where << " class " << c;
      EXPECT_GT(fast.class_distance[c], window) << where << " class " << c;
    }
  }
}

// Noisy copies of a few base paths at other speeds (so that classes are close and the bounds
// have to work), plus unrelated walks, a template of one frame and an empty one.
std::vector<Template> gesture_db(std::mt19937& rng, std::size_t dims, std::size_t classes, std::size_t per_class,
                                 float scale = 1) {
  std::uniform_int_distribution<std::size_t> len(8, 45);
  std::normal_distribution<float> jitter(0, 0.05f * scale);
  std::vector<Sequence> bases;
  for (std::size_t c = 0; c < classes; ++c) bases.push_back(walk(rng, 30, dims, 0.1f * scale));
  std::vector<Template> db;
  for (std::size_t t = 0; t < classes * per_class; ++t) {
    const Sequence& base = bases[t % classes];
    const std::size_t m = len(rng);
    std::vector<float> v(m * dims);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t from = j * (base.length() - 1) / std::max<std::size_t>(m - 1, 1);
      for (std::size_t k = 0; k < dims; ++k) v[j * dims + k] = base.frame(from)[k] + jitter(rng);
    }
    db.push_back({"c" + std::to_string(t % classes), Sequence(dims, std::move(v))});
  }
  db.push_back({"walk", walk(rng, 20, dims, 0.1f * scale)});
  db.push_back({"single", walk(rng, 1, dims, scale)});
  db.push_back({"c0", Sequence()});
  return db;
}

TEST(DtwSearch, PreparedIndexEqualsTheFullScan) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t dims = trial % 3 == 0 ? 18 : 1 + static_cast<std::size_t>(trial) % 7;
    const std::vector<Template> db = gesture_db(rng, dims, 2 + static_cast<std::size_t>(trial) % 6, 12);
    const TemplateIndex index(db);
    EXPECT_EQ(index.size(), db.size());
    for (int k = 0; k < 4; ++k) {
      // A performance of a template (a close call) or an unrelated walk.
      Sequence q = k < 3 ? db[static_cast<std::size_t>(trial * 7 + k) % (db.size() - 3)].sequence : walk(rng, 25, dims);
      if (k == 1) q = walk(rng, 1 + static_cast<std::size_t>(trial) % 50, dims);
      for (const int band : {-1, 0, 2, 8}) {
        for (const double relevance : {0.0, 0.25, 1.0}) {
          const SearchOptions fast{{band}, true, relevance}, full{{band}, false, relevance};
          const SearchResult a = index.nearest(q, fast), b = index.nearest(q, full);
          const std::string where = "trial " + std::to_string(trial) + " query " + std::to_string(k) + " band " +
                                    std::to_string(band) + " relevance " + std::to_string(relevance);
          expect_same_answer(a, b, relevance, where);
          expect_same_answer(nearest(q, db, fast), b, relevance, where + " (free)");
          EXPECT_EQ(b.dtw_evaluations, db.size());
          EXPECT_LE(a.dtw_evaluations, b.dtw_evaluations);
        }
      }
    }
  }
}

// With max_distance (a reject threshold) nothing above it needs to be exact: the answer is the
// full scan's when within it, nothing found otherwise.
TEST(DtwSearch, MaxDistanceLimitsWhatIsExact) {
  std::mt19937 rng(19);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t dims = 1 + static_cast<std::size_t>(trial) % 6;
    const std::vector<Template> db = gesture_db(rng, dims, 5, 10);
    const TemplateIndex index(db);
    const Sequence q = trial % 2 == 0 ? db[static_cast<std::size_t>(trial) * 3 % (db.size() - 3)].sequence : walk(rng, 28, dims);
    const double best = index.nearest(q, {{4}, false}).distance;
    for (const double max_distance : {best * 0.5, best, best * 1.1, best * 3}) {
      SearchOptions fast{{4}, true}, full{{4}, false};
      fast.max_distance = full.max_distance = max_distance;
      const SearchResult a = index.nearest(q, fast), b = index.nearest(q, full);
      expect_same_answer(a, b, 0.25, "trial " + std::to_string(trial), max_distance);
      if (best > max_distance) EXPECT_EQ(b.distance, kInfinity);
      else EXPECT_EQ(b.distance, best);
    }
  }
}

TEST(DtwSearch, FullScanDistancesAreTheReference) {
  std::mt19937 rng(12);
  const std::vector<Template> db = gesture_db(rng, 5, 4, 6);
  const TemplateIndex index(db);
  const Sequence q = walk(rng, 33, 5);
  for (const int band : {-1, 3}) {
    const SearchResult r = index.nearest(q, {{band}, false});
    std::vector<double> want(r.labels.size(), kInfinity);
    for (const Template& t : db) {
      const std::size_t c = static_cast<std::size_t>(std::find(r.labels.begin(), r.labels.end(), t.label) - r.labels.begin());
      if (t.sequence.length() > 0) want[c] = std::min(want[c], reference_dtw(q, t.sequence, band));
    }
    EXPECT_EQ(r.class_distance, want);
  }
}

// Values whose squares overflow or underflow in float: the float lower bounds of the search must
// then say nothing rather than something wrong.
TEST(DtwSearch, ExtremeValuesStayExact) {
  for (const float scale : {1e-21f, 1e-30f, 3e18f, 1e19f}) {
    std::mt19937 rng(13);
    const std::vector<Template> db = gesture_db(rng, 6, 4, 10, scale);
    const TemplateIndex index(db);
    for (int k = 0; k < 5; ++k) {
      const Sequence& q = db[static_cast<std::size_t>(k * 9) % (db.size() - 3)].sequence;
      for (const int band : {-1, 4}) {
        const SearchResult a = index.nearest(q, {{band}, true}), b = index.nearest(q, {{band}, false});
        expect_same_answer(a, b, 0.25, "scale " + std::to_string(scale));
      }
    }
  }
}

TEST(DtwSearch, BoundedDtwIsExactOrAbove) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> fraction(0.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t dims = 1 + static_cast<std::size_t>(trial) % 18;
    const Sequence a = walk(rng, 1 + static_cast<std::size_t>(trial) % 61, dims), b = walk(rng, 1 + static_cast<std::size_t>(trial * 7) % 53, dims);
    for (const int band : {-1, 0, 5}) {
      const double want = reference_dtw(a, b, band);
      if (!std::isfinite(want)) continue;
      const double limit = want * fraction(rng);
      const double got = dtw_bounded(a, b, {band}, limit);
      if (want <= limit) EXPECT_EQ(got, want) << trial;
      else EXPECT_TRUE(got == kInfinity || got == want) << trial;
    }
  }
}

TEST(DtwSearch, LongTemplatesAndManyQueryLengths) {
  std::mt19937 rng(15);
  std::vector<Template> db = gesture_db(rng, 3, 3, 5);
  db.push_back({"long", walk(rng, 4500, 3)});  // longer than the band rows kept per length
  const TemplateIndex index(db);
  for (std::size_t n = 1; n < 80; n += 2) {  // more query lengths than the index keeps boxes for
    const Sequence q = walk(rng, n, 3);
    expect_same_answer(index.nearest(q, {{6}, true}), index.nearest(q, {{6}, false}), 0.25, "n " + std::to_string(n));
  }
  const Sequence q = walk(rng, 4000, 3);
  expect_same_answer(index.nearest(q, {{40}, true}), index.nearest(q, {{40}, false}), 0.25, "long query");
}

TEST(DtwSearch, ConcurrentSearchesOnOneIndex) {
  std::mt19937 rng(16);
  const std::vector<Template> db = gesture_db(rng, 6, 6, 20);
  const TemplateIndex index(db);
  std::vector<Sequence> queries;
  for (int k = 0; k < 24; ++k) queries.push_back(walk(rng, 10 + static_cast<std::size_t>(k) * 3, 6));
  std::vector<SearchResult> want;
  for (const Sequence& q : queries) want.push_back(index.nearest(q, {{5}, false}));
  std::vector<std::vector<SearchResult>> got(4);
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < got.size(); ++w)
    threads.emplace_back([&, w] {
      for (std::size_t k = 0; k < queries.size(); ++k) got[w].push_back(index.nearest(queries[(k + w * 5) % queries.size()], {{5}, true}));
    });
  for (std::thread& t : threads) t.join();
  for (std::size_t w = 0; w < got.size(); ++w)
    for (std::size_t k = 0; k < queries.size(); ++k) expect_same_answer(got[w][k], want[(k + w * 5) % queries.size()], 0.25, "thread");
}

TEST(DtwSearch, IndexAssignAndEdgeCases) {
  std::mt19937 rng(17);
  const std::vector<Template> first = gesture_db(rng, 4, 3, 6), second = gesture_db(rng, 4, 5, 4);
  TemplateIndex index(first);
  index.assign(second);
  const TemplateIndex fresh(second);
  const Sequence q = walk(rng, 20, 4);
  expect_same_answer(index.nearest(q), fresh.nearest(q, {{-1}, false}), 0.25, "assigned");
  EXPECT_EQ(index.labels(), fresh.labels());
  // An empty query: nothing is near, nothing refused.
  const SearchResult none = index.nearest(Sequence());
  EXPECT_EQ(none.distance, kInfinity);
  EXPECT_EQ(none.best, 0u);
  // Other dims than the templates', or templates of mixed dims: refused.
  EXPECT_THROW(index.nearest(walk(rng, 5, 3)), DtwError);
  EXPECT_THROW(nearest(walk(rng, 5, 3), second), DtwError);
  std::vector<Template> mixed = second;
  mixed.push_back({"x", walk(rng, 5, 2)});
  EXPECT_THROW(TemplateIndex(mixed).nearest(q), DtwError);
  // An empty or moved-from index finds nothing.
  EXPECT_EQ(TemplateIndex().nearest(q).distance, kInfinity);
  TemplateIndex moved(first);
  const TemplateIndex taken(std::move(moved));
  EXPECT_EQ(taken.size(), first.size());
  EXPECT_EQ(moved.nearest(q).distance, kInfinity);  // NOLINT(bugprone-use-after-move): defined as empty
}

TEST(DtwSearch, TiesGoToTheLowerIndex) {
  const Sequence s(2, {0, 0, 1, 1, 2, 2});
  const std::vector<Template> db = {{"b", Sequence(2, {5, 5})}, {"a", s}, {"c", s}};
  const SearchResult r = nearest(s, db);
  EXPECT_EQ(r.best, 1u);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_EQ(r.labels, (std::vector<std::string>{"b", "a", "c"}));
  // Copies of one template in several classes and within one: the lowest index wins, and every
  // class holding a copy has the same exact distance.
  std::mt19937 rng(18);
  std::vector<Template> copies = gesture_db(rng, 3, 3, 8);
  const Template original = copies[5];
  for (const char* label : {"c1", "dup", "c1", "dup"}) copies.push_back({label, original.sequence});
  const Sequence q = walk(rng, 17, 3);
  const TemplateIndex index(copies);
  for (const int band : {-1, 4}) {
    const SearchResult fast = index.nearest(q, {{band}, true}), full = index.nearest(q, {{band}, false});
    expect_same_answer(fast, full, 0.25, "copies");
  }
  const SearchResult self = index.nearest(original.sequence, {{4}, true});
  EXPECT_EQ(self.best, 5u);
  EXPECT_EQ(self.distance, 0.0);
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
