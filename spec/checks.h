#pragma once
// Internal: range checks that phrase every problem the same way, with the allowed range:
//   "materials.cilia.shear_modulus_pa: -1 must be > 0 (allowed (0, 1e12])".
// Non-finite values are skipped here: the generic walk (validate.cpp) already reported them.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec::detail {

// %g without the "+" and leading zeros of the exponent: 1e+12 -> 1e12, 5e-07 -> 5e-7.
std::string format_number(double v);

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // (lo, ...
  bool hi_open = false;  // ..., hi)
  std::string describe() const;  // "(0, 1e12]", "> 0", "<= 10"
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

// Common ranges.
inline Range positive(double hi) { return {0, hi, true, false}; }       // (0, hi]
inline Range non_negative(double hi) { return {0, hi, false, false}; }  // [0, hi]
inline Range magnitude(double hi) { return {-hi, hi, false, false}; }   // [-hi, hi]

class Checker {
 public:
  explicit Checker(std::vector<FieldError>& out) : out_(out) {}
  void add(const std::string& path, const std::string& message) { out_.push_back({path, message}); }
  // Adds "<v> must be ..." when v is finite and outside r; returns whether v is acceptable.
  bool check(const std::string& path, double v, const Range& r);
  // For required quantities: an unset (zero) value reads "missing" rather than "0 must be > 0".
  bool require(const std::string& path, double v, const Range& r, const std::string& what);
  std::size_t count() const { return out_.size(); }

 private:
  std::vector<FieldError>& out_;
};

// Box corners (absent components unbounded): each set component within +-10 m and min <= max.
void check_bounds(const v1::Vec3& lo, const v1::Vec3& hi, const std::string& lo_path,
                  const std::string& hi_path, Checker& c);

}  // namespace metachron::spec::detail
