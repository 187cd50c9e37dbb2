#pragma once
// Helpers for tests that read the reference data (tests/common/reference_dir.h: where it is).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/mesh/lammps_data.h"
#include "core/scene/scene.h"
#include "tests/common/reference_dir.h"

namespace metachron::testing {

inline std::string ref(const std::string& rel) { return reference_path(rel); }

// Skipped with one line without the file, failed under METACHRON_REQUIRE_REFERENCE=1 (CI):
// tests/common/reference_dir.h.
#define REQUIRE_REFERENCE(path) REQUIRE_REFERENCE_PATH(path)

// LAMMPS dump frame: 9 header lines, then `id type x y z ix iy iz vx vy vz fx fy fz` sorted by id.
struct DumpFrame {
  long step = 0;
  std::vector<double> x, v, f;  // 3N, by id order
};

inline std::vector<DumpFrame> read_dump(const std::string& path) {
  std::ifstream in(path);
  std::vector<DumpFrame> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) continue;
    DumpFrame fr;
    std::getline(in, line);
    fr.step = std::stol(line);
    std::getline(in, line);  // ITEM: NUMBER OF ATOMS
    std::getline(in, line);
    const int n = std::stoi(line);
    std::getline(in, line);  // ITEM: BOX BOUNDS
    double len[3];
    for (double& l : len) {
      std::getline(in, line);
      std::istringstream bs(line);
      double lo, hi;
      bs >> lo >> hi;
      l = hi - lo;
    }
    std::getline(in, line);  // ITEM: ATOMS ...
    fr.x.resize(3 * n); fr.v.resize(3 * n); fr.f.resize(3 * n);
    for (int i = 0; i < n; ++i) {
      std::getline(in, line);
      std::istringstream ls(line);
      long id; int type, ix, iy, iz;
      double x, y, z;
      ls >> id >> type >> x >> y >> z >> ix >> iy >> iz;
      const int a = static_cast<int>(id - 1);
      // Unwrap periodic images.
      fr.x[3 * a] = x + ix * len[0]; fr.x[3 * a + 1] = y + iy * len[1]; fr.x[3 * a + 2] = z + iz * len[2];
      ls >> fr.v[3 * a] >> fr.v[3 * a + 1] >> fr.v[3 * a + 2] >> fr.f[3 * a] >> fr.f[3 * a + 1] >> fr.f[3 * a + 2];
    }
    frames.push_back(std::move(fr));
  }
  return frames;
}

// Whitespace table with '#' comments: rows of doubles.
inline std::vector<std::vector<double>> read_table(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> r;
    for (double v; ls >> v;) r.push_back(v);
    if (!r.empty()) rows.push_back(std::move(r));
  }
  return rows;
}

// Scene for an imported reference deck (file coefficients), built directly (no protobuf).
struct DeckOptions {
  std::string lam;
  double magnetic_zmax = INFINITY;          // elements with centroid z <= this are magnetic
  std::vector<double> angles_deg;           // per cilium (or one for all)
  double magnetization = 40000;             // A/m
  double field_t = 0, rate_deg_s = 30, phi0_deg = 0;
  bool clockwise = false;
  double g = -9.8;                          // m/s^2, z
  Vec3 offset;                              // mm
  double clamp_zmax = -INFINITY;            // clamp nodes with z <= this (mm)
  bool lock_sides_y = false;                // fy = 0 on y == 2 and y == 6 (robots)
  bool file_coefficients = true;
};

Scene deck_scene(const DeckOptions& o);

}  // namespace metachron::testing
