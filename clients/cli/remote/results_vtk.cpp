// `results`' VTK files: for a spec with full-state frames `run` also writes DIR/vtk/ (ParaView),
// which needs the mesh, so the model is rebuilt here from the job's spec, as `run` builds it.
#include <spdlog/spdlog.h>

#include "clients/cli/remote/remote_cmds.h"
#include "core/model/compile.h"
#include "core/observe/vtk.h"
#include "spec/translate.h"
#include "wire/wire.h"
#include "spec/prepare.h"

namespace metachron::cli {

void write_results_vtk(const v1::JobSpec& spec, const wire::FrameLog& frames, const std::string& dir) {
  if (spec.output().full_state_every() == 0) return;
  if (spec.geometry().has_lammps_data() && !spec.geometry().lammps_data().path().empty()) {
    spdlog::warn(
        "warning: no VTK files: the mesh is a file on the daemon's side (geometry.lammps_data.path); "
        "submit with --inline-data to get them");
    return;
  }
  try {
    const Model model = spec::prepare(spec).model;
    VtkWriter vtk(dir + "/vtk", model);
    v1::Frame frame;
    for (std::int64_t i = 0; i < frames.count(); ++i)
      if (frame.ParseFromString(frames.read(i)) && frame.positions_m_size() > 0)
        vtk.write_frame(wire::from_proto(frame));
  } catch (const std::exception& e) {  // the CSV files are written already; say what is missing
    spdlog::warn("warning: no VTK files: {}", e.what());
  }
}

}  // namespace metachron::cli
