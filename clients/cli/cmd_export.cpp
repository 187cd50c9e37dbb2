// `metachron export-lammps`: the compiled model in the reference's LAMMPS layout.
#include <filesystem>
#include <iostream>

#include "clients/cli/job.h"
#include "core/io_export.h"

namespace metachron::cli {

int cmd_export_lammps(const Args& args) {
  const std::string out_dir = require_out(args, "export-lammps");
  const Job job = load_job(args, "export-lammps");
  const spec::Prepared p = prepare_job(job);
  std::filesystem::create_directories(out_dir);
  const ExportedFiles files = export_lammps(p.scene, p.model, out_dir);
  for (const std::string* f : {&files.data_file, &files.forcex, &files.forcey, &files.forcez,
                               &files.gravity, &files.deck})
    if (!f->empty()) std::cout << *f << "\n";
  return kExitOk;
}

}  // namespace metachron::cli
