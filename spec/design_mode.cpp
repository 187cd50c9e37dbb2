#include "spec/design_mode.h"

#include <cmath>

#include "spec/checks.h"
#include "spec/preset_decks.h"

namespace metachron::spec {

using detail::format_number;

bool is_design_mode(const v1::JobSpec& spec) { return spec.solver().mode() == v1::Solver::DESIGN; }

namespace {
// The design wall over the spec's wall: its modulus, Poisson ratio, friction coefficient and
// height are kept; the laws become the design wall's unless the spec already names them.
void put_design_wall(v1::WallContact& w) {
  if (w.normal_model() != v1::Contact::COHESIVE_ZONE) {
    w.set_normal_model(v1::Contact::COHESIVE_ZONE);
    w.set_cohesion_j_per_m2(design::kCohesionJPerM2);
    w.set_cohesive_zone_length_m(design::kZoneLengthM);
  }
  if (w.tangential_model() != v1::Contact::MOLLIFIED_COULOMB) {
    w.set_tangential_model(v1::Contact::MOLLIFIED_COULOMB);
    w.set_slip_velocity_m_per_s(design::kSlipVelocityMPerS);
  }
  w.set_tangential_damping_ratio(0);  // the mollified law has no tangential damping
}

bool differs(double value, double calibrated) { return std::abs(value - calibrated) > 1e-9 * std::abs(calibrated); }
}  // namespace

v1::JobSpec resolve_mode(const v1::JobSpec& spec) {
  if (!is_design_mode(spec)) return spec;
  v1::JobSpec r = spec;
  auto* s = r.mutable_solver();
  s->set_method(v1::Solver::IMPLICIT);
  s->set_temperature_j(0);
  s->set_time_step_s(0);
  s->set_multi_rate(false);
  if (r.has_field()) r.mutable_field()->set_source_reach_m(0);  // the explicit solvers' cache of the sources' field
  if (r.contact().wall().enabled()) put_design_wall(*r.mutable_contact()->mutable_wall());
  return r;
}

void validate_mode(const v1::JobSpec& spec, std::vector<FieldError>& out) {
  const auto mode = spec.solver().mode();
  if (mode != v1::Solver::MODE_UNSPECIFIED && mode != v1::Solver::FAITHFUL && mode != v1::Solver::DESIGN) {
    out.push_back({"solver.mode", std::to_string(static_cast<int>(mode)) +
                                      " is not a mode (allowed FAITHFUL or DESIGN; unset = FAITHFUL)"});
  }
}

std::vector<std::string> design_calibration_warnings(const v1::JobSpec& spec) {
  std::vector<std::string> w;
  if (!is_design_mode(spec)) return w;
  const std::string where = " (docs/validation.md, \"The design mode against the faithful mode\")";
  const std::string& preset = spec.preset();
  const bool crawler = preset.rfind("crawl-", 0) == 0;
  if (!crawler)
    w.push_back("DESIGN mode outside its calibration: calibrated and checked on the crawling presets (crawl-*), "
                "this spec is " + (preset.empty() ? std::string("not a preset") : "from preset " + preset) + where);
  const auto& f = spec.field();
  if (f.has_program() || f.sources_size() > 0)
    w.push_back("DESIGN mode outside its calibration: calibrated with the uniform field rotating at a constant rate, "
                "this spec has a field program or field sources" + where);
  else if (f.rotation_rate_deg_per_s() != 0) {
    const double period = 360.0 / std::abs(f.rotation_rate_deg_per_s());
    if (std::abs(period / design::kCalibratedPeriodS - 1) > design::kPeriodTolerance)
      w.push_back("DESIGN mode outside its calibration: calibrated at the " + format_number(design::kCalibratedPeriodS) +
                  "-s field period, this run's is " + format_number(period) + " s" + where);
  }
  if (crawler && differs(f.magnitude_t(), detail::deck(detail::Scenario::kCrawling).field_t))
    w.push_back("DESIGN mode outside its calibration: calibrated at the crawling decks' field of " +
                format_number(detail::deck(detail::Scenario::kCrawling).field_t) + " T, this run's is " +
                format_number(f.magnitude_t()) + " T" + where);
  const auto& wall = spec.contact().wall();
  if (wall.enabled()) {
    if (differs(wall.friction_coefficient(), design::kCalibratedFrictionCoefficient))
      w.push_back("DESIGN mode outside its calibration: calibrated with the decks' floor friction coefficient " +
                  format_number(design::kCalibratedFrictionCoefficient) + ", this run's is " +
                  format_number(wall.friction_coefficient()) + where);
    v1::WallContact d = wall;  // the wall as the mode runs it (not the whole spec: it may carry a data file)
    put_design_wall(d);
    if (differs(d.cohesion_j_per_m2(), design::kCohesionJPerM2) || differs(d.cohesive_zone_length_m(), design::kZoneLengthM) ||
        differs(d.slip_velocity_m_per_s(), design::kSlipVelocityMPerS) || d.agitation_load_n() != 0)
      w.push_back("DESIGN mode outside its calibration: the spec's own design wall (cohesion " +
                  format_number(d.cohesion_j_per_m2()) + " J/m2, zone " + format_number(d.cohesive_zone_length_m()) +
                  " m, slip speed " + format_number(d.slip_velocity_m_per_s()) + " m/s, agitation load " +
                  format_number(d.agitation_load_n()) + " N) instead of the calibrated " +
                  format_number(design::kCohesionJPerM2) + ", " + format_number(design::kZoneLengthM) + ", " +
                  format_number(design::kSlipVelocityMPerS) + ", 0" + where);
  }
  return w;
}

}  // namespace metachron::spec
