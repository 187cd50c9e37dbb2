// The self-contact candidate list (core/contact/self_contact.h) against a brute-force O(n^2)
// search: the same pairs, in (i, j) order, whatever the cloud (dense clusters, a node far out,
// exclusions), histories carried across rebuilds, and no rebuild while nothing moved half a skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "core/contact/self_contact.h"

namespace metachron {
namespace {

// Node i excludes i + 1 (and i + 1 excludes i): a chain's bonded neighbours.
SelfContact chain_contact(int n, double radius, double skin) {
  SelfContact sc;
  sc.enabled = true;
  sc.radius = radius;
  sc.skin = skin;
  sc.excluded_start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    if (i > 0) sc.excluded.push_back(i - 1);
    if (i + 1 < n) sc.excluded.push_back(i + 1);
    sc.excluded_start[i + 1] = static_cast<int>(sc.excluded.size());
  }
  return sc;
}

std::vector<std::pair<int, int>> brute_force(const SelfContact& sc, const std::vector<double>& x) {
  const int n = static_cast<int>(x.size() / 3);
  const double cut = 2 * sc.radius + sc.skin;
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double r2 = 0;
      for (int d = 0; d < 3; ++d) r2 += (x[3 * i + d] - x[3 * j + d]) * (x[3 * i + d] - x[3 * j + d]);
      if (r2 < cut * cut && !sc.excluded_pair(i, j)) out.push_back({i, j});
    }
  return out;
}

std::vector<std::pair<int, int>> listed(const SelfContactState& st) {
  std::vector<std::pair<int, int>> out;
  for (const auto& p : st.pairs) out.push_back({p.i, p.j});
  return out;
}

// A loose cloud with dense clumps (many pairs per cell), plus two close nodes ~1e6 mm out (the
// last but two and the last; not chain neighbours): their cells are beyond the grid's 21-bit
// range and get clamped, yet they must still find each other.
std::vector<double> cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-5, 5), clump(-0.3, 0.3);
  std::vector<double> x;
  for (int i = 0; i < n; ++i) {
    const bool dense = i % 3 == 0;
    for (int d = 0; d < 3; ++d) x.push_back(dense ? 1.0 + clump(rng) : box(rng));
  }
  x.insert(x.end(), {1e6, 2e6, -3e6, 4.9, -4.9, 4.9, 1e6 + 0.1, 2e6, -3e6 + 0.05});
  return x;
}

TEST(SelfContactList, SamePairsAsBruteForceInOrder) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> x = cloud(1500, seed);
    const int n = static_cast<int>(x.size() / 3);
    const SelfContact sc = chain_contact(n, 0.1, 0.05);
    SelfContactState st;
    update_pair_list(sc, x.data(), n, st);
    const auto expected = brute_force(sc, x);
    ASSERT_GT(expected.size(), 1000u) << "the cloud must test many pairs";
    EXPECT_EQ(listed(st), expected) << "seed " << seed;
    EXPECT_EQ(st.pairs.back().i, n - 3) << "the far pair is found";
    EXPECT_EQ(st.pairs.back().j, n - 1);
    EXPECT_EQ(st.rebuilds, 1);
  }
}

TEST(SelfContactList, HistoriesCarriedAndRebuildOnlyPastHalfTheSkin) {
  std::vector<double> x = cloud(600, 7);
  const int n = static_cast<int>(x.size() / 3);
  const SelfContact sc = chain_contact(n, 0.1, 0.05);
  SelfContactState st;
  update_pair_list(sc, x.data(), n, st);
  ASSERT_GT(st.pairs.size(), 10u);
  for (size_t q = 0; q < st.pairs.size(); ++q) {
    st.pairs[q].history.xi[0] = 1.0 + q;  // a mark per pair
    st.pairs[q].touching = 1;
  }
  const auto before = st.pairs;

  // Every node moves by less than half the skin: the list stays as it is.
  for (int i = 0; i < n; ++i) x[3 * i] += 0.024;
  update_pair_list(sc, x.data(), n, st);
  EXPECT_EQ(st.rebuilds, 1);

  // One clump node moves 0.2 mm: a rebuild; the pairs that stay keep their marks, new ones start clean.
  x[3 * 0 + 1] += 0.2;
  update_pair_list(sc, x.data(), n, st);
  EXPECT_EQ(st.rebuilds, 2);
  EXPECT_EQ(listed(st), brute_force(sc, x));
  int kept = 0, fresh = 0;
  for (const auto& p : st.pairs) {
    const auto it = std::find_if(before.begin(), before.end(), [&](const ContactPair& b) { return b.i == p.i && b.j == p.j; });
    if (it != before.end()) {
      ++kept;
      EXPECT_EQ(p.history.xi[0], it->history.xi[0]);
      EXPECT_EQ(p.touching, 1);
    } else {
      ++fresh;
      EXPECT_EQ(p.history.xi[0], 0.0);
      EXPECT_EQ(p.touching, 0);
    }
  }
  EXPECT_GT(kept, 10);
  EXPECT_GT(fresh, 0) << "node 0's move must bring new partners";
}

TEST(SelfContactList, CopiesCarryTheListNotTheScratch) {
  const std::vector<double> x = cloud(300, 11);
  const int n = static_cast<int>(x.size() / 3);
  const SelfContact sc = chain_contact(n, 0.1, 0.05);
  SelfContactState st;
  update_pair_list(sc, x.data(), n, st);
  SelfContactState copy = st;
  EXPECT_EQ(listed(copy), listed(st));
  EXPECT_TRUE(copy.scratch.by_cell.empty());
  // The copy rebuilds from its own (empty) buffers to the same list.
  copy.x_at_build.clear();
  update_pair_list(sc, x.data(), n, copy);
  EXPECT_EQ(listed(copy), listed(st));
}

}  // namespace
}  // namespace metachron
