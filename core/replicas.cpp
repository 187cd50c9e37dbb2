#include "core/replicas.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <numbers>
#include <sstream>
#include <thread>

#include "core/observe/scatter.h"

namespace metachron {

std::vector<std::uint64_t> replica_seeds(const SolverSettings& solver) {
  std::vector<std::uint64_t> seeds;
  for (int r = 0; r < std::max(1, solver.replicas); ++r) seeds.push_back(solver.seed + static_cast<std::uint64_t>(r));
  return seeds;
}

Model replica_model(const Model& base, std::uint64_t seed) {
  Model m = base;
  m.solver.seed = seed;
  m.solver.threads = 1;
  m.solver.replicas = 1;
  return m;
}

void for_each_replica(int count, int parallel, const std::function<void(int)>& body) {
  std::vector<std::exception_ptr> errors(count);
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int r = next++; r < count; r = next++) {
      try {
        body(r);
      } catch (...) {
        errors[r] = std::current_exception();
      }
    }
  };
  const int workers = std::clamp(parallel, 1, std::max(1, count));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

namespace {
std::string num(double v) { return json_number(v); }

// One figure over the replicas: every replica's value (null where it has none) and the scatter
// of the finite ones.
std::string figure_json(const std::vector<double>& values) {
  std::vector<double> finite;
  std::ostringstream o;
  o << "{\"values\": [";
  for (size_t r = 0; r < values.size(); ++r) {
    o << (r ? ", " : "") << num(values[r]);
    if (std::isfinite(values[r])) finite.push_back(values[r]);
  }
  const Scatter s = scatter(finite);
  o << "], \"n\": " << s.n << ", \"mean\": " << num(s.n ? s.mean : NAN) << ", \"sd\": " << num(s.sd)
    << ", \"standard_error\": " << num(s.se()) << "}";
  return o.str();
}

template <class Get>
std::vector<double> collect(const std::vector<ReplicaFigures>& runs, Get get) {
  std::vector<double> v;
  for (const ReplicaFigures& r : runs) v.push_back(get(r));
  return v;
}

bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
}  // namespace

ReplicaFigures replica_figures(const Summary& s) {
  constexpr double kDeg = 180 / std::numbers::pi;
  ReplicaFigures f;
  f.complete = s.complete;
  f.displacement_per_cycle = s.displacement_per_cycle;
  if (s.has_body) {
    f.body_rotation_deg = s.body_rotation * kDeg;
    f.rolled = s.rolled ? 1.0 : 0.0;
  }
  if (s.has_contact) {
    f.mean_contact_nodes = s.mean_contact_nodes;
    f.liftoffs = static_cast<double>(s.liftoffs);
  }
  f.wall_seconds = s.wall_seconds;
  return f;
}

std::string replicas_json(const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& folders,
                          const std::vector<ReplicaFigures>& runs) {
  const bool complete = std::all_of(runs.begin(), runs.end(), [](const ReplicaFigures& r) { return r.complete; });
  std::ostringstream o;
  o << "{\n  \"complete\": " << (complete ? "true" : "false") << ",\n  \"replicas\": " << runs.size()
    << ",\n  \"seeds\": [";
  for (size_t r = 0; r < seeds.size(); ++r) o << (r ? ", " : "") << seeds[r];
  o << "],\n  \"runs\": [";
  for (size_t r = 0; r < folders.size(); ++r) o << (r ? ", " : "") << "\"" << folders[r] << "\"";
  o << "],\n  \"figures\": {";
  const std::pair<const char*, std::vector<double>> figures[] = {
      {"displacement_per_cycle_mm", collect(runs, [](const ReplicaFigures& r) { return r.displacement_per_cycle; })},
      {"body_rotation_deg", collect(runs, [](const ReplicaFigures& r) { return r.body_rotation_deg; })},
      {"rolled", collect(runs, [](const ReplicaFigures& r) { return r.rolled; })},
      {"mean_contact_nodes", collect(runs, [](const ReplicaFigures& r) { return r.mean_contact_nodes; })},
      {"liftoffs", collect(runs, [](const ReplicaFigures& r) { return r.liftoffs; })},
      {"wall_seconds", collect(runs, [](const ReplicaFigures& r) { return r.wall_seconds; })},
  };
  bool first = true;
  for (const auto& [name, values] : figures) {
    // The crawl is always listed (null where below a cycle); the others where any run has them.
    if (!first && !any_finite(values)) continue;
    o << (first ? "\n" : ",\n") << "    \"" << name << "\": " << figure_json(values);
    first = false;
  }
  o << "\n  }\n}\n";
  return o.str();
}

}  // namespace metachron
