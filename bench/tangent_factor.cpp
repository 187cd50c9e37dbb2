// Cost of the implicit solver's kept factorization (core/solver/tangent_factor.h) on a preset's
// tangent at the reference state, with the mass/drag coefficient of a step of H ms: the first
// factorization (with the symbolic analysis), later ones, one solve, and the solve's relative
// residual, in double and in single precision, unsplit and split (split_ldlt.h) at one and two
// threads, with the speed-ups over the unsplit one measured in the same run.
//   build/bench/tangent_factor [REF_DIR] [--preset NAME] [--h-ms H]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/bench_args.h"
#include "validation/paper_runs.h"
#include "core/solver/tangent_factor.h"
#include "core/solver/tangent_matrix.h"

using namespace metachron;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Timing {
  double first = 0, factor = 0, solve = 0, residual = 0;
  std::int64_t nonzeros = 0;
  int separator = 0;
};

Timing measure(bool single, const std::vector<std::uint8_t>& part, int threads, const Eigen::SparseMatrix<double>& A,
               const Eigen::VectorXd& b) {
  Timing t;
  TangentFactor f(single, part, threads);
  auto t0 = Clock::now();
  if (!f.factorize(A)) throw std::runtime_error("the tangent could not be factorized");
  t.first = since(t0);
  const int reps = 5;
  t0 = Clock::now();
  for (int r = 0; r < reps; ++r) f.factorize(A);
  t.factor = since(t0) / reps;
  Eigen::VectorXd x;
  t0 = Clock::now();
  for (int r = 0; r < 4 * reps; ++r) f.solve(b, x);
  t.solve = since(t0) / (4 * reps);
  t.residual = (A * x - b).norm() / b.norm();
  t.nonzeros = f.factor_nonzeros();
  t.separator = f.separator_size();
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  std::string ref = "../shared/reference", preset_name = "crawl-anti-6d";
  double h = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto fail = [](const std::string& why) { std::fprintf(stderr, "tangent_factor: %s\n", why.c_str()); };
    if (a == "--preset") preset_name = bench::flag_value(argc, argv, i, fail);
    else if (a == "--h-ms") h = std::atof(bench::flag_value(argc, argv, i, fail).c_str());
    else if (!a.empty() && a[0] != '-') ref = a;
    else {
      std::fprintf(stderr, "usage: tangent_factor [REF_DIR] [--preset NAME] [--h-ms H]\n");
      return 2;
    }
  }
  if (!(h > 0)) {
    std::fprintf(stderr, "tangent_factor: --h-ms must be > 0\n");
    return 2;
  }
  try {
    const Model m = spec::prepare(paper::preset(preset_name, {"solver.temperature_j=0"}, ref)).model;
    TangentMatrix tm(m);
    const double mass_coeff = 1 / (h * h) + (m.solver.drag_time > 0 ? 1 / (h * m.solver.drag_time) : 0.0);
    std::vector<double> x(3 * m.node_count);
    for (int i = 0; i < m.node_count; ++i)
      for (int d = 0; d < 3; ++d) x[3 * i + d] = m.reference[i][d];
    tm.assemble(m, x.data(), mass_coeff, nullptr, 1);
    const auto& A = tm.matrix();
    std::printf("%s: %d nodes, %ld dofs, %ld nonzeros, step %g ms\n", preset_name.c_str(), m.node_count,
                (long)A.rows(), (long)A.nonZeros(), h);
    // Assembly of the tangent (springs copied, volume-term Hessians, mass diagonal), 1 and 2 threads.
    double assemble_ms[2];
    for (int t = 1; t <= 2; ++t) {
      const int reps = 20;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < reps; ++r) tm.assemble(m, x.data(), mass_coeff, nullptr, t);
      assemble_ms[t - 1] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
    }
    std::printf("assembly: %.2f ms (1 thread), %.2f ms (2 threads)\n", assemble_ms[0], assemble_ms[1]);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(A.rows());
    // Unsplit (one part, AMD on the whole tangent) and split (two halves + separator,
    // split_ldlt.h) at one and two threads.
    const std::vector<std::uint8_t> none, split = tm.dof_parts(m);
    std::printf("%-22s %10s %10s %10s %9s %10s %9s\n", "", "nnz(L)", "separator", "first_ms", "factor_ms", "solve_ms",
                "rel_resid");
    Timing base[2];
    for (int single = 0; single < 2; ++single)
      for (int variant = 0; variant < 3; ++variant) {
        const int threads = variant == 2 ? 2 : 1;
        const Timing t = measure(single != 0, variant == 0 ? none : split, threads, A, b);
        if (variant == 0) base[single] = t;
        char name[64];
        std::snprintf(name, sizeof name, "%s %s %dt", single ? "single" : "double", variant == 0 ? "unsplit" : "split",
                      threads);
        std::printf("%-22s %10lld %10d %10.1f %9.1f %10.2f %9.2e   factor x%.2f solve x%.2f\n", name,
                    static_cast<long long>(t.nonzeros), t.separator, 1e3 * t.first, 1e3 * t.factor, 1e3 * t.solve,
                    t.residual, base[single].factor / t.factor, base[single].solve / t.solve);
      }
    std::printf("(x: speed-up over the unsplit factorization of the same precision, this run)\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tangent_factor: %s\n", e.what());
    return 1;
  }
  return 0;
}
