// Observers added with the presets: the body's rotation (rolling detection), contact
// statistics and field-on cycles in the summary, and the VTK writer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/mesh/generators.h"
#include "core/model/compile.h"
#include "core/observe/frame.h"
#include "core/observe/summary.h"
#include "core/observe/vtk.h"
#include "core/solver/integrator.h"
#include "core/util/bytes.h"

namespace metachron {
namespace {

constexpr double kPi = std::numbers::pi;

// A small free robot: 2 cilia, coarse mesh, placed 1 mm up.
Model small_robot() {
  CarpetParams p;
  p.cilia_count = 2;
  p.cilium_length = 1.6;
  p.mesh_size = 0.8;
  p.orientation = CarpetParams::kInvertedOnFloor;
  Scene s;
  s.mesh = generate_carpet(p).mesh;
  s.element_material.assign(s.mesh.element_count(), {62.08, 3042, 3.0});
  s.element_magnetization.assign(s.mesh.element_count(), Vec3{});
  s.placement_offset = {1, 2, 3};
  s.field = {0.01, 2 * kPi / 1000, 0, false, 300};  // 1 s period, on after 0.3 s
  s.solver.duration = 1;
  return compile(s);
}

// Positions of the model's reference pose turned by `angle` about y through its centroid
// (angle counted from +x towards +z, like Frame::body_rotation) and shifted by `shift`.
std::vector<double> turned(const Model& m, double angle, Vec3 shift = {}) {
  Vec3 c;
  for (const Vec3& r : m.reference) c += r;
  c *= 1.0 / m.node_count;
  std::vector<double> x(3 * m.node_count);
  for (int i = 0; i < m.node_count; ++i) {
    const Vec3 p = m.reference[i] - c;
    x[3 * i] = c.x + shift.x + std::cos(angle) * p.x - std::sin(angle) * p.z;
    x[3 * i + 1] = c.y + shift.y + p.y;
    x[3 * i + 2] = c.z + shift.z + std::sin(angle) * p.x + std::cos(angle) * p.z;
  }
  return x;
}

TEST(PresetsObserve, BodyRotationIsTheBestFitTurnAboutY) {
  const Model m = small_robot();
  ASSERT_FALSE(m.body_nodes.empty());
  for (double a : {0.0, 0.3, -1.2, 3.0})
    EXPECT_NEAR(body_rotation(m, turned(m, a, {5, 0, -1})), a, 1e-12) << a;
}

Frame frame_at(const Model& m, double t, double angle, Vec3 shift, int touching) {
  State s = initial_state(m);
  s.time = t;
  s.x = turned(m, angle, shift);
  Frame f = observe(m, s, 0, false);
  for (auto& c : f.cilia) {
    c.contact_nodes = touching;
    c.contact_tangential = {0.5, 0, 0};
  }
  return f;
}

TEST(PresetsObserve, SummaryDetectsRollingAndCountsCyclesFromTheFieldStart) {
  Model m = small_robot();
  m.wall.enabled = true;  // the summary reports contact statistics when there is a floor
  SummaryBuilder rolling, rocking;
  // Frames every 50 ms for 1.3 s; the field is on from 0.3 s (one 1-s cycle). The rolling body
  // turns clockwise by 20 deg per frame (-1.44 turns in all, wrapping through +-180 deg);
  // the rocking one by +-10 deg. Both crawl +2 mm per cycle after the field starts.
  for (int k = 0; k <= 26; ++k) {
    const double t = 50.0 * k, x = t < 300 ? 0.0 : 2.0 * (t - 300) / 1000;
    rolling.add(frame_at(m, t, -k * 20 * kPi / 180, {x, 0, 0}, 3));
    rocking.add(frame_at(m, t, (k % 2 ? 10 : -10) * kPi / 180, {x, 0, 0}, 1));
  }
  const Summary r = rolling.finish(m), q = rocking.finish(m);
  EXPECT_NEAR(r.field_cycles, 1.0, 1e-12);
  EXPECT_NEAR(r.displacement_per_cycle, 2.0, 1e-9);
  EXPECT_TRUE(r.has_body);
  EXPECT_NEAR(r.body_rotation, -520 * kPi / 180, 1e-9);
  EXPECT_TRUE(r.rolled);
  EXPECT_FALSE(q.rolled);
  EXPECT_NEAR(q.max_abs_body_rotation, 20 * kPi / 180, 1e-9);  // relative to the first frame
  // Contact statistics are means over frames (here constant), reported per cilium.
  ASSERT_EQ(r.mean_cilium_contact_nodes.size(), 2u);
  EXPECT_DOUBLE_EQ(r.mean_cilium_contact_nodes[1], 3);
  EXPECT_DOUBLE_EQ(r.mean_friction[0].x, 0.5);
  EXPECT_DOUBLE_EQ(r.mean_abs_friction[0], 0.5);
  const std::string json = summary_json(r);
  EXPECT_NE(json.find("\"rolled\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"mean_friction_n\": [0.0005, 0]"), std::string::npos) << json;
}

// With a field program the cycles are the turns its angle made: a pause counts for nothing.
TEST(PresetsObserve, AFieldProgramsCyclesAreTheTurnsOfItsAngle) {
  Model m = small_robot();  // on from 0.3 s
  m.field.rate_rad_per_ms = 0;
  m.field.program.segments = {{500, 2 * kPi, false, 1, false, {}}, {500, 0, false, 1, false, {}}};
  m.field.program.repeat = true;
  SummaryBuilder b;
  for (int k = 0; k <= 26; ++k) {  // to 1.3 s: one turn in 0.5 s, then held
    const double t = 50.0 * k;
    b.add(frame_at(m, t, 0, {t < 300 ? 0.0 : 3.0 * (t - 300) / 1000, 0, 0}, 1));
  }
  const Summary s = b.finish(m);
  EXPECT_NEAR(s.field_cycles, 1.0, 1e-12);
  EXPECT_NEAR(s.displacement_per_cycle, 3.0, 1e-9);
}

// A window a thousandth of a turn short of a whole cycle still has a speed per cycle (the decks'
// 12.0005-s period over a user's 12 s); a tenth short has none.
TEST(PresetsObserve, ACycleShortByLessThanAThousandthCounts) {
  const Model m = small_robot();  // the field on from 0.3 s, 1-s period
  for (const auto& [end_ms, speed] : std::vector<std::pair<double, bool>>{{1299.6, true}, {1200.0, false}}) {
    SummaryBuilder b;
    for (double t = 0; t < end_ms; t += 50) b.add(frame_at(m, t, 0, {t < 300 ? 0.0 : 2.0 * (t - 300) / 1000, 0, 0}, 1));
    b.add(frame_at(m, end_ms, 0, {2.0 * (end_ms - 300) / 1000, 0, 0}, 1));
    const Summary s = b.finish(m);
    EXPECT_EQ(std::isfinite(s.displacement_per_cycle), speed) << end_ms << " ms: " << s.field_cycles << " cycles";
    if (speed) {
      EXPECT_NEAR(s.displacement_per_cycle, 2.0, 1e-9);
    }
  }
}

// A lift-off is a frame in which a cilium touching the floor at the previous frame touches it
// nowhere; the count survives a checkpoint, and only an IMPLICIT run is warned about it (its tips
// leave the explicit solver's path there, docs/solvers.md).
TEST(PresetsObserve, SummaryCountsLiftOffsAndWarnsTheImplicitSolverOfThem) {
  Model m = small_robot();
  m.wall.enabled = true;
  const int touching[] = {3, 3, 0, 0, 2, 1, 0, 4};  // two lift-offs per cilium
  auto summarize = [&](SolverMethod method, bool through_checkpoint) {
    m.solver.method = method;
    SummaryBuilder b;
    for (int k = 0; k < 8; ++k) {
      b.add(frame_at(m, 50.0 * k, 0, {}, touching[k]));
      if (through_checkpoint && k == 2) {  // stopped right after the first lift-off
        ByteWriter w;
        b.save(w);
        const std::string bytes = w.bytes();
        ByteReader r(bytes);
        SummaryBuilder resumed;
        resumed.load(r);
        b = resumed;
      }
    }
    return b.finish(m);
  };
  const Summary explicit_run = summarize(SolverMethod::kExplicit, false);
  ASSERT_EQ(explicit_run.cilium_liftoffs.size(), 2u);
  EXPECT_EQ(explicit_run.cilium_liftoffs[0], 2);
  EXPECT_EQ(explicit_run.cilium_liftoffs[1], 2);
  EXPECT_EQ(explicit_run.liftoffs, 4);
  EXPECT_TRUE(explicit_run.warnings.empty());
  const Summary implicit_run = summarize(SolverMethod::kImplicit, true);
  EXPECT_EQ(implicit_run.liftoffs, 4);
  ASSERT_EQ(implicit_run.warnings.size(), 1u);
  EXPECT_NE(implicit_run.warnings[0].find("4 lift-offs of 2 of 2 cilia"), std::string::npos) << implicit_run.warnings[0];
  const std::string json = summary_json(implicit_run);
  EXPECT_NE(json.find("\"liftoffs\": 4}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"warnings\": [\"IMPLICIT solver on a gait whose tips lift off"), std::string::npos) << json;
  EXPECT_NE(summary_json(explicit_run).find("\"warnings\": []"), std::string::npos);
  // Without a floor nothing touches, so nothing is counted or warned about.
  m.wall.enabled = false;
  const Summary no_floor = summarize(SolverMethod::kImplicit, false);
  EXPECT_EQ(no_floor.liftoffs, 0);
  EXPECT_TRUE(no_floor.warnings.empty());
}

// Array of a raw-appended .vtu whose DataArray tag follows `anchor`, read back as T.
template <class T>
std::vector<T> appended_array(const std::string& vtu, const std::string& anchor) {
  const size_t at = vtu.find(anchor);
  if (at == std::string::npos) throw std::runtime_error("no " + anchor);
  const size_t off_at = vtu.find("offset=\"", at) + 8;
  const size_t offset = std::stoull(vtu.substr(off_at, vtu.find('"', off_at) - off_at));
  const std::string marker = "<AppendedData encoding=\"raw\">\n_";
  const size_t base = vtu.find(marker) + marker.size() + offset;
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, vtu.data() + base, sizeof bytes);
  std::vector<T> v(bytes / sizeof(T));
  std::memcpy(v.data(), vtu.data() + base + sizeof bytes, bytes);
  return v;
}

TEST(PresetsObserve, VtkFilesForFullStateFrames) {
  const Model m = small_robot();
  const std::string dir = ::testing::TempDir() + "/metachron_vtk_test";
  std::filesystem::remove_all(dir);
  VtkWriter w(dir, m);
  State s = initial_state(m);
  Frame f = observe(m, s, 0, false);
  EXPECT_FALSE(w.write_frame(f));  // no positions: not a full-state frame
  for (int k = 0; k < 3; ++k) {
    s.time = 10.0 * k;
    f = observe(m, s, k, true);
    EXPECT_TRUE(w.write_frame(f));
  }
  EXPECT_EQ(w.frames_written(), 3);
  std::ifstream pvd(dir + "/frames.pvd");
  std::stringstream text;
  text << pvd.rdbuf();
  EXPECT_NE(text.str().find("timestep=\"0.02\" part=\"0\" file=\"frame_000002.vtu\""), std::string::npos)
      << text.str();
  ASSERT_TRUE(std::filesystem::exists(dir + "/frame_000001.vtu"));
  std::ifstream file(dir + "/frame_000002.vtu", std::ios::binary);
  const std::string vtu((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_EQ(vtu, vtu_file(m, s.x, 0.02));
  EXPECT_NE(vtu.find("NumberOfPoints=\"" + std::to_string(m.node_count) + "\" NumberOfCells=\"" +
                     std::to_string(m.mesh.element_count()) + "\""),
            std::string::npos);
  // The binary arrays read back as VTK's raw appended format defines them: positions in metres
  // (placement included) exactly, zero displacement, hexahedra with the mesh's connectivity.
  const auto points = appended_array<double>(vtu, "<Points>\n<DataArray");
  ASSERT_EQ(points.size(), 3u * m.node_count);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) ASSERT_EQ(points[3 * i + d], s.x[3 * i + d] * 1e-3) << i;
  for (double u : appended_array<double>(vtu, "Name=\"displacement_m\"")) ASSERT_EQ(u, 0.0);
  const auto conn = appended_array<std::int32_t>(vtu, "Name=\"connectivity\"");
  ASSERT_EQ(conn.size(), 8u * m.mesh.element_count());
  for (int e = 0; e < m.mesh.element_count(); ++e)
    for (int a = 0; a < 8; ++a) ASSERT_EQ(conn[8 * e + a], m.mesh.elements[e][a]);
  const auto offsets = appended_array<std::int32_t>(vtu, "Name=\"offsets\"");
  EXPECT_EQ(offsets.back(), 8 * m.mesh.element_count());
  const auto types = appended_array<std::uint8_t>(vtu, "Name=\"types\"");
  EXPECT_EQ(std::count(types.begin(), types.end(), 12), m.mesh.element_count());
  const auto parts = appended_array<std::int32_t>(vtu, "Name=\"part\"");  // the point data's
  ASSERT_EQ(parts.size(), static_cast<size_t>(m.node_count));
  EXPECT_EQ(*std::max_element(parts.begin(), parts.end()), static_cast<int>(m.cilia.size()));
  EXPECT_EQ(parts[m.cilia[0].tip_nodes[0]], 1);
  EXPECT_THROW(vtu_file(m, std::vector<double>(3), 0), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace metachron
