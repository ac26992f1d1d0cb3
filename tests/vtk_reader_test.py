#!/usr/bin/python3
"""VTK's own XML reader (Debian python3-vtk9, as in ParaView) opens sphlab's binary VTU frames:
same points and fields as the CSV frame of the same step, velocity as a 3-vector, integer ids.
usage: vtk_reader_test.py SPHLAB_BINARY SCENE_FOLDER"""
import csv
import os
import subprocess
import sys
import tempfile

import vtk

sphlab, scratch = sys.argv[1], tempfile.mkdtemp()
scene = os.path.join(scratch, "scene.json")
with open(scene, "w") as f:
    f.write('{"dimension": 2, "domain": {"min": [0, 0], "max": [1, 1], "walls": ["left", "right", "bottom"]},'
            ' "fluid": [{"min": [0, 0], "max": [0.3, 0.3], "spacing": 0.03}],'
            ' "models": {"observers": ["snapshots"]}, "output": {"interval": 0.01, "formats": ["vtu", "csv"]},'
            ' "run": {"t_end": 0.02, "time_step": {"type": "fixed", "dt": 1e-4}}}')
out = os.path.join(scratch, "out")
subprocess.run([sphlab, "run", scene, "--out", out, "-q"], check=True)

reader = vtk.vtkXMLUnstructuredGridReader()
reader.SetFileName(os.path.join(out, "particles", "frame_000002.vtu"))
reader.Update()
grid = reader.GetOutput()
data = grid.GetPointData()
with open(os.path.join(out, "particles", "frame_000002.csv")) as f:
    rows = list(csv.DictReader(f))
assert grid.GetNumberOfPoints() == len(rows) == 100, grid.GetNumberOfPoints()
velocity = data.GetArray("velocity")
assert data.GetArray("velocity").GetNumberOfComponents() == 3
assert data.GetArray("id").GetDataTypeAsString() in ("long long", "long"), data.GetArray("id").GetDataTypeAsString()
assert data.GetArray("kind").GetDataTypeAsString() == "unsigned char"
ids, rho = data.GetArray("id"), data.GetArray("rho")
for i, row in enumerate(rows):
    x = grid.GetPoint(i)
    assert abs(x[0] - float(row["x"])) < 1e-9 and abs(x[1] - float(row["y"])) < 1e-9
    v = velocity.GetTuple3(i)
    assert abs(v[0] - float(row["vx"])) < 1e-9 and v[2] == 0.0
    assert ids.GetValue(i) == int(float(row["id"])) and abs(rho.GetValue(i) - float(row["rho"])) < 1e-6
print("VTK reads the frame: %d points, arrays %s" % (grid.GetNumberOfPoints(),
      [data.GetArrayName(k) for k in range(data.GetNumberOfArrays())]))
