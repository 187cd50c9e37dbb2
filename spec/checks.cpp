#include "spec/checks.h"

#include <cstdio>

namespace metachron::spec::detail {

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  std::string s(buf);
  if (const std::size_t e = s.find('e'); e != std::string::npos) {
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    const bool neg = !exp.empty() && exp[0] == '-';
    if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) exp.erase(0, 1);
    while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
    s = mant + "e" + (neg ? "-" : "") + exp;
  }
  return s;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string(lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
           (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + format_number(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + format_number(hi);
  return "any finite number";
}

bool Checker::check(const std::string& path, double v, const Range& r) {
  if (!std::isfinite(v)) return false;  // reported by the finiteness walk
  if (r.contains(v)) return true;
  const bool below = r.lo_open ? v <= r.lo : v < r.lo;
  std::string msg = format_number(v) + " must be ";
  if (below)
    msg += std::string(r.lo_open ? "> " : ">= ") + format_number(r.lo);
  else
    msg += std::string(r.hi_open ? "< " : "<= ") + format_number(r.hi);
  if (std::isfinite(r.lo) && std::isfinite(r.hi)) msg += " (allowed " + r.describe() + ")";
  add(path, msg);
  return false;
}

bool Checker::require(const std::string& path, double v, const Range& r, const std::string& what) {
  if (v == 0 && !r.contains(0)) {
    add(path, "missing: " + what + ", allowed " + r.describe());
    return false;
  }
  return check(path, v, r);
}

void check_bounds(const v1::Vec3& lo, const v1::Vec3& hi, const std::string& lo_path,
                  const std::string& hi_path, Checker& c) {
  const bool has_lo[3] = {lo.has_x(), lo.has_y(), lo.has_z()};
  const bool has_hi[3] = {hi.has_x(), hi.has_y(), hi.has_z()};
  const double vlo[3] = {lo.x(), lo.y(), lo.z()}, vhi[3] = {hi.x(), hi.y(), hi.z()};
  const char* axis[3] = {"x", "y", "z"};
  const std::string lo_name = lo_path.substr(lo_path.rfind('.') + 1);
  for (int k = 0; k < 3; ++k) {
    if (has_lo[k]) c.check(lo_path + "." + axis[k], vlo[k], magnitude(10));
    if (has_hi[k]) c.check(hi_path + "." + axis[k], vhi[k], magnitude(10));
    if (has_lo[k] && has_hi[k] && vlo[k] > vhi[k])
      c.add(hi_path + "." + axis[k], format_number(vhi[k]) + " must be >= " + lo_name + "." +
                                         axis[k] + " (" + format_number(vlo[k]) + ")");
  }
}

}  // namespace metachron::spec::detail
