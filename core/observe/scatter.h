#pragma once
// Seed-to-seed scatter of a per-run figure: the decks run with thermal noise, so one run is one
// sample. Mean, sample standard deviation and standard error of the mean.
#include <cmath>
#include <vector>

namespace metachron {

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

}  // namespace metachron
