#pragma once
// Seed-to-seed scatter of a per-run figure (crawl per cycle): the decks run with thermal noise,
// so one run per preset cannot tell "faster" from "luckier". Used by bench/paper_checks.cpp
// (crawl --seeds) and tested in tests/physics/test_seed_scatter.cpp.
#include <cmath>
#include <string>
#include <vector>

namespace metachron::paper {

struct Scatter {
  int n = 0;
  double mean = 0;
  double sd = NAN;      // sample standard deviation (n - 1); NaN below two runs
  double se() const { return n >= 2 ? sd / std::sqrt(static_cast<double>(n)) : NAN; }
};

inline Scatter scatter(const std::vector<double>& v) {
  Scatter s;
  s.n = static_cast<int>(v.size());
  if (s.n == 0) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n >= 2) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

// Is `a` faster (larger |mean|) than `b` beyond the scatter? Decided when the gap between the
// mean speeds exceeds `sigmas` standard errors of the difference (~95 % for 2); with fewer than
// two runs of either there is no scatter to compare with and the plain comparison decides,
// flagged as not measured.
struct Ranking {
  enum Verdict { kFaster, kSlower, kWithinScatter } verdict = kWithinScatter;
  double gap = 0;          // |mean a| - |mean b|
  double se = NAN;         // standard error of the gap; NaN when unmeasured
  bool scatter_measured() const { return !std::isnan(se); }
};

inline Ranking rank(const Scatter& a, const Scatter& b, double sigmas = 2) {
  Ranking r;
  r.gap = std::abs(a.mean) - std::abs(b.mean);
  if (a.n >= 2 && b.n >= 2) r.se = std::sqrt(a.se() * a.se() + b.se() * b.se());
  const double bar = r.scatter_measured() ? sigmas * r.se : 0;
  r.verdict = r.gap > bar ? Ranking::kFaster : r.gap < -bar ? Ranking::kSlower : Ranking::kWithinScatter;
  return r;
}

}  // namespace metachron::paper
