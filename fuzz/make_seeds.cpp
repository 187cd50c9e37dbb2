// Writes the fuzz targets' seed inputs into DIR/<target>/ (scripts/fuzz.sh): every preset's
// spec as JSON (native geometry), LAMMPS data files exported from small compiled models, and
// frame files of a few frames. Made from the code itself, so that a clone without the
// reference decks fuzzes from realistic inputs too.
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/io_export.h"
#include "core/model/compile.h"
#include "spec/presets.h"
#include "spec/spec_io.h"
#include "spec/translate.h"
#include "metachron/v1/simulator.pb.h"
#include "wire/frame_log.h"

using namespace metachron;
namespace fs = std::filesystem;

namespace {
void write_text(const fs::path& p, const std::string& s) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f || std::fwrite(s.data(), 1, s.size(), f) != s.size() || std::fclose(f) != 0)
    throw std::runtime_error(p.string() + ": cannot write");
}

// A model small enough to export in milliseconds and to mutate quickly (a few kB): the preset
// with short cilia and the coarsest mesh its geometry allows.
void export_data(const std::string& preset, const fs::path& out) {
  spec::JobSpec s = spec::make_preset(preset);
  if (s.geometry().has_single_cilium()) {
    auto* g = s.mutable_geometry()->mutable_single_cilium();
    g->set_mesh_size_m(g->diameter_m());
    g->set_length_m(2 * g->diameter_m());
  } else if (s.geometry().has_carpet()) {
    auto* g = s.mutable_geometry()->mutable_carpet();
    g->set_cilia_count(2);
    g->set_mesh_size_m(g->cilium_diameter_m());
    g->set_cilium_length_m(2 * g->cilium_diameter_m());
    g->set_pitch_m(1.1 * g->cilium_diameter_m());
    g->set_substrate_width_m(1.1 * g->cilium_diameter_m());
    g->set_substrate_margin_m(0);
    s.clear_constraints();  // the preset's node boxes are for its own geometry
  }
  const Scene scene = spec::to_scene(s);
  const Model model = compile(scene);
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".d");
  const ExportedFiles files = export_lammps(scene, model, tmp.string());
  fs::rename(files.data_file, out);
  fs::remove_all(tmp);
}

void frame_file(const fs::path& p, int frames, int cilia, bool full_state) {
  fs::remove(p);
  wire::FrameLog log(p.string(), wire::FrameLog::Mode::kAppend);
  for (int i = 0; i < frames; ++i) {
    v1::Frame f;
    f.set_index(i);
    f.set_step(1000 * i);
    f.set_time_s(0.01 * i);
    f.set_field_angle_deg(5.0 * i);
    f.set_field_time_s(0.01 * i - 0.005);
    for (int c = 0; c < cilia; ++c) {
      auto* cf = f.add_cilia();
      cf->mutable_tip_m()->set_x(0.004 * c);
      cf->mutable_tip_m()->set_z(0.004);
      cf->mutable_contact_force_n()->set_z(1e-5 * c);
      cf->set_contact_nodes(static_cast<unsigned>(c));
    }
    f.mutable_centroid_m()->set_x(0.001 * i);
    if (full_state)
      for (int q = 0; q < 24; ++q) f.add_positions_m(1e-4 * q);
    log.append(f.SerializeAsString());
  }
  log.sync();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  try {
    for (const char* t : {"fuzz_jobspec", "fuzz_lammps_data", "fuzz_frame_log"}) fs::create_directories(dir / t);
    for (const auto& p : spec::preset_list())
      write_text(dir / "fuzz_jobspec" / (p.name + ".json"), spec::to_json(spec::make_preset(p.name)));
    export_data("single-cilium-90", dir / "fuzz_lammps_data" / "single-cilium.lam");
    export_data("crawl-anti-6d", dir / "fuzz_lammps_data" / "crawler-2-cilia.lam");
    frame_file(dir / "fuzz_frame_log" / "three-frames", 3, 2, false);
    frame_file(dir / "fuzz_frame_log" / "full-state", 2, 1, true);
    frame_file(dir / "fuzz_frame_log" / "empty", 0, 0, false);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
