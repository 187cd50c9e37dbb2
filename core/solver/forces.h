#pragma once
// Total nodal force of the model at (x, v, t): springs + volume term + magnetic + gravity
// (+ drag/noise when a thermostat is on), then per-axis zeroing of constrained nodes.
#include <cstdint>
#include <vector>

#include "core/model/model.h"
#include "core/solver/state.h"
#include "core/util/errors.h"

namespace metachron {

// Scratch memory for force evaluation, sized once per model.
struct ForceWorkspace {
  explicit ForceWorkspace(const Model& model);
  std::vector<double> element_scratch;  // 24 per element
  // For each of the 3N noise components c, the half of a draw's hashing that depends on c alone
  // (noise_uniform_keyed), on models with a thermostat's noise; empty otherwise.
  std::vector<std::uint64_t> noise_hash;
  // The non-uniform field's element forces (24 per FieldLoad slot), and the mesh element at which
  // that field was last found not finite (-1: none; written by a force pass, read by
  // check_field_finite after it).
  std::vector<double> field_scratch;
  int field_bad = -1;
  // The sources' field carried between evaluations (FieldCache): enabled by the explicit
  // solvers, whose steps move the Gauss points by nanometres; the implicit solver, whose Newton
  // tangent is the exact field's, evaluates it afresh.
  FieldCache field_cache;
  FieldSnapshot field_now;  // the sources at the evaluation's time (one snapshot for all threads)
  void cache_field(bool on) { field_cache.enabled = on && field_cache.reach > 0 && !field_cache.points.empty(); }
  void sync_field_cache() { field_cache.stale = true; }  // a checkpoint: the next evaluation samples afresh
};

// The sources at `time` into ws.field_now and, where the workspace caches their field, the cache's
// epoch begun for them: the cache to pass to FieldLoad, or null (sampled afresh). Once per force
// evaluation, by one thread.
FieldCache* begin_field(const Model& model, ForceWorkspace& ws, double time);

// Throws SimulationError naming the source when the last force pass found the non-uniform field
// not finite at an element (a node reached a magnet or left a table's grid).
void check_field_finite(const Model& model, ForceWorkspace& ws, const double* x, double time);

struct ForceInputs {
  const double* x;
  const double* v;    // velocity seen by velocity-dependent forces (LAMMPS: half-step)
  double time;        // ms, for the field program
  std::int64_t step;  // for the noise stream
  double dt;          // ms, for the noise amplitude and the contact histories
  bool setup = false;           // first evaluation of a run: contact histories are not advanced
  State* contact = nullptr;     // contact histories to use and update; null = no contact
  // Implicit solver: floor contact set, Coulomb caps and friction smoothing lengths fixed for the
  // step (per node; wall_force_smoothed); null = the explicit law (contact decided by the
  // overlap, cap from the current normal force).
  const std::uint8_t* wall_set = nullptr;
  const double* wall_cap = nullptr;
  const double* wall_eps = nullptr;
  // Implicit solver: node-node friction smoothed with the step's caps (self_contact.h); null =
  // the explicit law.
  const PairFrictionSmoothing* pair_smoothing = nullptr;
  // Multi-rate explicit step (docs/solvers.md, "Multi-rate floor contact"): nodes with
  // fine[i] != 0 are the ones near the floor, which take sub-steps of fine_dt. Their noise
  // amplitude, floor-history increment and kick use fine_dt and their noise is drawn from the
  // sub-step stream at fine_step; null = one rate for every node.
  const std::uint8_t* fine = nullptr;
  double fine_dt = 0;
  std::int64_t fine_step = 0;
  // Explicit integrators: each node's floor force times its step (dt, or fine_dt for a fine
  // node) is added here (3N, State::floor_impulse); null = not integrated (the implicit solver's
  // trial evaluations; it integrates the accepted step's force itself).
  double* floor_impulse = nullptr;
};

// f = total force (overwritten). Throws SimulationError on an inverted element.
void compute_forces(const Model& model, ForceWorkspace& ws, const ForceInputs& in, double* f);

// The fused per-step force evaluation, to be called by every thread of an enclosing parallel
// region (or serially): f_i = gravity + springs + volume term + magnetic + drag/noise, then the
// axis locks; if kick_v is given, also v_i += kick * f_i / m_i. One element pass and one node
// pass with a fixed summation order, so the result is bit-identical for any thread count.
// An inverted element's index is stored in `inverted` (shared by the region; -1 stays -1).
void force_pass(const Model& model, ForceWorkspace& ws, const ForceInputs& in, double* f, double* kick_v,
                double kick, int& inverted);

// The multi-rate sub-step's force on the fine nodes only (serial; the few nodes near the floor):
// the volume term of `elements` (every element touching a fine node) into the workspace, then
// f_i for each i in `nodes`, as force_pass computes it with dt = in.fine_dt and the sub-step
// noise stream; node-node contact forces are the ones of the last prepare_contact. Returns an
// inverted element's index or -1.
int fine_node_forces(const Model& model, ForceWorkspace& ws, const ForceInputs& in, const std::vector<int>& nodes,
                     const std::vector<int>& elements, double* f);

// Serial part of contact, run before force_pass: sizes the wall state, updates the pair list
// and computes node-node contact forces into state.self.force.
// `pairs_stale`: the pair list's staleness as found by mark_pair_list_stale (-1: find out here).
void prepare_contact(const Model& model, const ForceInputs& in, int pairs_stale = -1);

// Internal (elastic) forces only: springs + volume term. Used for statics and stability.
void internal_forces(const Model& model, ForceWorkspace& ws, const double* x, double* f);

// Uniform [0,1) deviate of a counter-based stream: reproducible for any thread count.
// noise_uniform(seed, step, c) == noise_uniform_keyed(noise_step_key(seed, step), c); the key is
// what a step shares, so the hot loop hashes it once. The multi-rate sub-steps draw from a
// stream of their own (noise_substep_key), so no two draws of one node coincide.
double noise_uniform(std::uint64_t seed, std::int64_t step, std::uint64_t component);
std::uint64_t noise_step_key(std::uint64_t seed, std::int64_t step);
std::uint64_t noise_substep_key(std::uint64_t seed, std::int64_t substep);
double noise_uniform_keyed(std::uint64_t key, std::uint64_t component);

}  // namespace metachron
