#pragma once
// Full-state frames as VTK for ParaView: one UnstructuredGrid file (.vtu: XML header, arrays as
// raw binary appended data, UInt64 sizes, the machine's byte order) per frame that carries node
// positions, and a collection (.pvd) that lists them with their times, so
// ParaView opens the whole run as one time series. SI units like every result file (m, s).
//   frame_000012.vtu: points (current positions, m); point data displacement_m (from the
//     reference pose, placement included) and part (cilium number 1.., 0 = substrate/body);
//     cell data part (same numbering); hexahedra (VTK type 12, node order as core/mesh/hex_mesh.h).
//   frames.pvd: rewritten after every frame, so an interrupted run leaves a valid collection.
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/observe/frame.h"

namespace metachron {

class VtkWriter {
 public:
  // Creates `dir`; throws std::runtime_error on I/O failure.
  VtkWriter(const std::string& dir, const Model& model);
  // Writes the frame when it carries positions (full-state frames); others are skipped.
  // Returns whether a file was written.
  bool write_frame(const Frame& f);
  int frames_written() const { return static_cast<int>(entries_.size()); }
  // Resume: keeps the collection's entries of frames up to `last_frame` (frames.pvd as written
  // before), so the resumed run's collection lists them too.
  void resume_after(std::int64_t last_frame);

 private:
  struct Entry {
    double time_s;
    std::string file;
  };
  void write_collection() const;
  std::string dir_;
  const Model& model_;
  std::vector<Entry> entries_;
};

// The .vtu file of one state (positions 3N, mm), as bytes; exposed for tests.
std::string vtu_file(const Model& model, const std::vector<double>& positions, double time_s);

}  // namespace metachron
