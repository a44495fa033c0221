#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/timestamp_association.hpp"

namespace kf {
namespace {

// associate.py written out literally: every pair within the limit, sorted, taken greedily.
std::vector<TimestampMatch> brute_force(const std::vector<double>& a, const std::vector<double>& b,
                                        double max_difference) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> potential;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (std::abs(a[i] - b[j]) < max_difference)
        potential.emplace_back(std::abs(a[i] - b[j]), i, j);
  std::sort(potential.begin(), potential.end());
  std::vector<bool> used_a(a.size()), used_b(b.size());
  std::vector<TimestampMatch> out;
  for (const auto& [d, i, j] : potential) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    out.push_back({i, j});
  }
  std::sort(out.begin(), out.end(), [](auto& x, auto& y) { return x.first_index < y.first_index; });
  return out;
}

TEST(Association, GreedyUniqueSmallestDifferenceFirst) {
  // Depth 1.000 and 1.010 both have colour 1.012 nearest; 1.010 is closer, so it wins and
  // 1.000 falls back to 0.990 (10 ms), not to 1.012.
  const std::vector<double> depth = {1.000, 1.010, 2.000};
  const std::vector<double> color = {0.990, 1.012, 2.030};
  const auto m = associate_timestamps(depth, color, 0.02);
  ASSERT_EQ(m.size(), 2u);  // 2.000 vs 2.030: 30 ms, over the limit
  EXPECT_EQ(m[0].first_index, 0u);
  EXPECT_EQ(m[0].second_index, 0u);
  EXPECT_EQ(m[1].first_index, 1u);
  EXPECT_EQ(m[1].second_index, 1u);
}

TEST(Association, LimitIsStrictAndEmptyListsGiveNothing) {
  EXPECT_TRUE(associate_timestamps({1.0}, {1.5}, 0.5).empty());  // |d| == limit: rejected
  EXPECT_EQ(associate_timestamps({1.0}, {1.25}, 0.5).size(), 1u);
  EXPECT_TRUE(associate_timestamps({}, {1.0}, 0.5).empty());
  EXPECT_TRUE(associate_timestamps({1.0}, {}, 0.5).empty());
}

TEST(Association, MatchesTheLiteralAlgorithmOnRandomStreams) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.012, 0.012);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> a, b;
    double ta = 0, tb = 0.005 * trial;
    for (int i = 0; i < 200; ++i) {
      ta += 1.0 / 30 + jitter(rng);
      tb += 1.0 / 30 + jitter(rng);
      a.push_back(ta);
      if (i % 17 != 3) b.push_back(tb);  // dropped frames
    }
    const auto fast = associate_timestamps(a, b, 0.02);
    const auto slow = brute_force(a, b, 0.02);
    ASSERT_EQ(fast.size(), slow.size()) << "trial " << trial;
    for (std::size_t k = 0; k < fast.size(); ++k) {
      EXPECT_EQ(fast[k].first_index, slow[k].first_index);
      EXPECT_EQ(fast[k].second_index, slow[k].second_index);
    }
  }
}

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

Pairs pairs_of(const std::vector<TimestampMatch>& matches) {
  Pairs out;
  for (const TimestampMatch& m : matches) out.emplace_back(m.first_index, m.second_index);
  return out;
}

TEST(Association, IdenticalStampsMatchOneToOne) {
  const std::vector<double> t = {1.0, 1.1, 1.2, 1.3};
  EXPECT_EQ(pairs_of(associate_timestamps(t, t)), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
}

TEST(Association, MaxDifferenceIsStrict) {
  // 0.25 is exact in binary, so the difference is exactly max_difference: no match.
  EXPECT_TRUE(associate_timestamps({0.5}, {0.75}, 0.25).empty());
  EXPECT_EQ(pairs_of(associate_timestamps({0.5}, {0.75}, 0.2500001)), (Pairs{{0, 0}}));
  EXPECT_EQ(pairs_of(associate_timestamps({1.0}, {1.0199})), (Pairs{{0, 0}}));
  EXPECT_TRUE(associate_timestamps({1.0}, {1.0201}).empty());
  EXPECT_TRUE(associate_timestamps({1.0}, {1.0}, 0.0).empty());
}

TEST(Association, GreedyByDifferenceUsesEachStampOnce) {
  // 0.9 is nearest to both 0 and 1; 1 is closer, so 0 stays unmatched (a per-stamp nearest
  // search would match 0.9 twice).
  EXPECT_EQ(pairs_of(associate_timestamps({0.0, 1.0}, {0.9}, 2.0)), (Pairs{{1, 0}}));
  EXPECT_EQ(pairs_of(associate_timestamps({0.9}, {0.0, 1.0}, 2.0)), (Pairs{{0, 1}}));
}

TEST(Association, ResultSortedByTimeAfterGreedyPicks) {
  // The closest pair (10, 9.9) is picked first; the result is still in time order.
  const auto m = associate_timestamps({0.0, 5.0, 10.0}, {0.5, 5.5, 9.9}, 1.0);
  EXPECT_EQ(pairs_of(m), (Pairs{{0, 0}, {1, 1}, {2, 2}}));
}

TEST(Association, TiesResolvedByFirstThenSecondStamp) {
  // 1 is exactly 1 s from both 0 and 2: associate.py's tuple sort takes the earlier one.
  EXPECT_EQ(pairs_of(associate_timestamps({0.0, 2.0}, {1.0}, 1.5)), (Pairs{{0, 0}}));
  EXPECT_EQ(pairs_of(associate_timestamps({1.0}, {0.0, 2.0}, 1.5)), (Pairs{{0, 0}}));
}

TEST(Association, OffsetIsAddedToTheSecondStamps) {
  EXPECT_EQ(pairs_of(associate_timestamps({10.0, 11.0}, {0.0, 1.0}, 0.02, 10.0)),
            (Pairs{{0, 0}, {1, 1}}));
  EXPECT_TRUE(associate_timestamps({10.0}, {0.0}, 0.02, 0.0).empty());
}

TEST(Association, RejectsBadInput) {
  EXPECT_THROW(associate_timestamps({1.0}, {1.0}, -0.1), Error);
  EXPECT_THROW(associate_timestamps({1.0}, {1.0}, std::nan("")), Error);
  EXPECT_THROW(associate_timestamps({1.0, 1.0}, {1.0}), Error);
  EXPECT_THROW(associate_timestamps({1.0}, {2.0, 1.0}), Error);
}

}  // namespace
}  // namespace kf
