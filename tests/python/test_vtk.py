"""The README's first job (examples/first_cycle.json, its full-state frames on) read back with
VTK's own reader (Debian's python3-vtk9), as ParaView would: every .vtu listed in frames.pvd is a
valid unstructured grid of hexahedra with positive volumes, the sizes of summary.json, times that
equal the collection's and the frames', and positions that are the reference pose plus the
stored displacement. Run by ctest with /usr/bin/python3; $METACHRON is the CLI, $EXAMPLE the spec."""
import csv
import json
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

CLI = os.environ["METACHRON"]
EXAMPLE = os.environ["EXAMPLE"]


class VtkOfTheFirstJob(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="metachron-vtk-")
        cls.run_dir = os.path.join(cls.root, "run")
        # Two seconds of the example's cycle keep the test short; the frames are the example's.
        subprocess.run([CLI, "run", EXAMPLE, "--out", cls.run_dir, "--quiet", "--set", "solver.duration_s=2"], check=True)
        with open(os.path.join(cls.run_dir, "summary.json")) as f:
            cls.summary = json.load(f)
        with open(os.path.join(EXAMPLE)) as f:
            cls.every = json.load(f)["output"]["full_state_every"]
        cls.pvd = ET.parse(os.path.join(cls.run_dir, "vtk", "frames.pvd")).getroot()
        with open(os.path.join(cls.run_dir, "centroid.csv"), newline="") as f:
            cls.frames = {int(r["frame"]): float(r["time_s"]) for r in csv.DictReader(f)}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def read(self, name):
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(self.run_dir, "vtk", name))
        r.Update()
        self.assertEqual(r.GetErrorCode(), 0, name)
        return r.GetOutput()

    def test_the_collection_lists_every_full_state_frame(self):
        self.assertGreater(self.every, 0, "the example must write full-state frames")
        sets = self.pvd.findall("./Collection/DataSet")
        want = [k for k in sorted(self.frames) if k % self.every == 0]
        self.assertEqual([d.get("file") for d in sets], ["frame_%06d.vtu" % k for k in want])
        for d, k in zip(sets, want):
            self.assertAlmostEqual(float(d.get("timestep")), self.frames[k], places=9)

    def test_every_frame_reads_as_hexahedra_of_the_model(self):
        reference = None
        for d in self.pvd.findall("./Collection/DataSet"):
            g = self.read(d.get("file"))
            self.assertEqual(g.GetNumberOfPoints(), self.summary["nodes"])
            self.assertEqual(g.GetNumberOfCells(), self.summary["elements"])
            types = vtk_to_numpy(g.GetCellTypesArray())
            self.assertTrue((types == vtk.VTK_HEXAHEDRON).all())
            sizes = vtk.vtkCellSizeFilter()
            sizes.SetInputData(g)
            sizes.Update()
            volume = vtk_to_numpy(sizes.GetOutput().GetCellData().GetArray("Volume"))
            self.assertGreater(volume.min(), 0, d.get("file"))
            time = vtk_to_numpy(g.GetFieldData().GetArray("TimeValue"))[0]
            self.assertAlmostEqual(time, float(d.get("timestep")), places=9)
            pose = vtk_to_numpy(g.GetPoints().GetData()) - vtk_to_numpy(g.GetPointData().GetArray("displacement_m"))
            if reference is None:
                reference = pose
            self.assertLess(abs(pose - reference).max(), 1e-15)  # the same reference pose every frame
            part = vtk_to_numpy(g.GetPointData().GetArray("part"))
            self.assertEqual(int(part.max()), self.summary["cilia"])

    def test_the_cilium_moves_between_frames(self):
        sets = self.pvd.findall("./Collection/DataSet")
        first, last = self.read(sets[0].get("file")), self.read(sets[-1].get("file"))
        d0 = vtk_to_numpy(first.GetPointData().GetArray("displacement_m"))
        d1 = vtk_to_numpy(last.GetPointData().GetArray("displacement_m"))
        self.assertGreater(abs(d1 - d0).max(), 1e-4)  # over 0.1 mm in two seconds of field


if __name__ == "__main__":
    unittest.main(verbosity=2)
