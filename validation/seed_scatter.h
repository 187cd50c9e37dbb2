#pragma once
// Seed-to-seed scatter of a per-run figure (crawl per cycle): the decks run with thermal noise,
// so one run per preset cannot tell "faster" from "luckier". Used by bench/paper_checks.cpp
// (crawl --seeds) and tested in tests/physics/test_seed_scatter.cpp.
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/observe/scatter.h"

namespace metachron::paper {

using metachron::Scatter;
using metachron::scatter;

// Student's t distribution: the probability that T > t for `dof` degrees of freedom (real, > 0),
// through the regularized incomplete beta function, P(T > t) = I_{dof/(dof+t^2)}(dof/2, 1/2) / 2
// for t >= 0. Seed studies have few runs (2-10), where the normal approximation ("2 standard
// errors") is far too confident: with 2 runs a side, 2 standard errors is a one-sided p of ~0.1.
namespace detail {
// I_x(a, b) by its continued fraction (modified Lentz), valid for x < (a + 1) / (a + b + 2).
inline double beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-15;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  d = 1 / (std::abs(d) < tiny ? tiny : d);
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    for (int odd = 0; odd < 2; ++odd) {
      const double num = odd ? -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
                             : m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
      d = 1 + num * d;
      d = 1 / (std::abs(d) < tiny ? tiny : d);
      c = 1 + num / c;
      if (std::abs(c) < tiny) c = tiny;
      h *= c * d;
      if (odd && std::abs(c * d - 1) < eps) return h;
    }
  }
  return h;
}
inline double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_fraction(a, b, x) / a;
  return 1 - front * beta_fraction(b, a, 1 - x) / b;
}
}  // namespace detail

inline double student_t_tail(double t, double dof) {
  const double half = 0.5 * detail::incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? half : 1 - half;
}

// Is `a` faster (larger |mean|) than `b` beyond the scatter? Welch's t-test (unequal variances,
// Welch-Satterthwaite degrees of freedom), one-sided: decided when the probability of a gap at
// least this large between two presets of equal speed is below `alpha` (0.025: 1.96 standard
// errors for many runs, 2.3 at 9 degrees of freedom, 4.3 at 2). With fewer than two runs of
// either there is no scatter to compare with and the plain comparison decides, flagged as not
// measured.
struct Ranking {
  enum Verdict { kFaster, kSlower, kWithinScatter } verdict = kWithinScatter;
  double gap = 0;          // |mean a| - |mean b|
  double se = NAN;         // standard error of the gap; NaN when unmeasured
  double dof = NAN;        // Welch-Satterthwaite degrees of freedom
  double p = NAN;          // one-sided: P(a gap >= |gap| | equal speeds)
  bool scatter_measured() const { return !std::isnan(se); }
  double t() const { return gap / se; }
};

inline Ranking rank(const Scatter& a, const Scatter& b, double alpha = 0.025) {
  Ranking r;
  r.gap = std::abs(a.mean) - std::abs(b.mean);
  if (a.n < 2 || b.n < 2) {
    r.verdict = r.gap > 0 ? Ranking::kFaster : r.gap < 0 ? Ranking::kSlower : Ranking::kWithinScatter;
    return r;
  }
  const double va = a.se() * a.se(), vb = b.se() * b.se();
  r.se = std::sqrt(va + vb);
  if (!(r.se > 0)) {  // identical runs on both sides: no scatter, any gap is beyond it
    r.dof = a.n + b.n - 2;
    r.p = r.gap == 0 ? 0.5 : 0;
  } else {
    r.dof = (va + vb) * (va + vb) / (va * va / (a.n - 1) + vb * vb / (b.n - 1));
    r.p = student_t_tail(std::abs(r.gap) / r.se, r.dof);
  }
  if (r.p < alpha) r.verdict = r.gap > 0 ? Ranking::kFaster : Ranking::kSlower;
  return r;
}

// Do two ensembles (e.g. the same preset under two solvers) have the same mean? Welch's t-test,
// two-sided, on the signed means: p is the probability of a gap at least this large if they
// do. NaN p with fewer than two runs on either side.
struct SameMean {
  double gap = 0;   // mean a - mean b
  double se = NAN, dof = NAN, p = NAN;
};

inline SameMean same_mean(const Scatter& a, const Scatter& b) {
  SameMean r;
  r.gap = a.mean - b.mean;
  if (a.n < 2 || b.n < 2) return r;
  const double va = a.se() * a.se(), vb = b.se() * b.se();
  r.se = std::sqrt(va + vb);
  if (!(r.se > 0)) {
    r.dof = a.n + b.n - 2;
    r.p = r.gap == 0 ? 1 : 0;
    return r;
  }
  r.dof = (va + vb) * (va + vb) / (va * va / (a.n - 1) + vb * vb / (b.n - 1));
  r.p = 2 * student_t_tail(std::abs(r.gap) / r.se, r.dof);
  return r;
}

// "anti-6d is the fastest" (Fig. 5b) over the presets that ran (speed: preset -> its runs'
// scatter): fastest only if faster than every other one beyond the scatter. No verdict when
// anti-6d or every other preset is missing: a ranking against nothing would be a vacuous PASS.
struct FastestVerdict {
  bool pass = false;
  std::string what;                                       // the verdict's line
  std::vector<std::pair<std::string, Ranking>> rankings;  // anti-6d against each other preset
};

inline std::optional<FastestVerdict> anti6d_fastest(const std::map<std::string, Scatter>& speed) {
  const auto a6 = speed.find("crawl-anti-6d");
  if (a6 == speed.end() || speed.size() < 2) return std::nullopt;
  FastestVerdict v;
  std::string slower, within;
  bool measured = true;
  for (const auto& [name, s] : speed) {
    if (name == a6->first) continue;
    const Ranking r = rank(a6->second, s);
    v.rankings.emplace_back(name, r);
    measured &= r.scatter_measured();
    std::string& list = r.verdict == Ranking::kSlower ? slower : within;
    if (r.verdict != Ranking::kFaster) list += (list.empty() ? "" : ", ") + name;
  }
  v.what = "anti-6d is the fastest";
  if (speed.size() < 7) v.what += " of the " + std::to_string(speed.size()) + " presets run (not all seven)";
  if (!slower.empty()) v.what += " - slower than " + slower;
  if (!within.empty()) v.what += " - not told apart from " + within + " by the seeds' scatter";
  if (slower.empty() && within.empty() && measured) v.what += " (beyond the seeds' scatter: Welch's t, one-sided p < 0.025)";
  if (!measured) v.what += " [one run of some presets: scatter not measured; --seeds A,B,...]";
  v.pass = slower.empty() && within.empty();
  return v;
}

}  // namespace metachron::paper
