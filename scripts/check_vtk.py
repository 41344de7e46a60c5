#!/usr/bin/env python3
"""Reads a VTK series written by `--vtk` with VTK's own XML reader, as ParaView does.

    pip install vtk && python3 scripts/check_vtk.py out/vtk/soilbag_50kpa.pvd

Prints, for the first and last saved state, each part's points, cells and arrays with
their ranges; fails if VTK cannot read a file or a count does not match.
"""
import os
import sys
import xml.etree.ElementTree as ET

import vtk  # noqa: E402  (pip install vtk)


def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit(f"VTK could not read {path}")
    return r.GetOutput()


def main(pvd):
    root = ET.parse(pvd).getroot()
    sets = root.findall("./Collection/DataSet")
    if not sets:
        sys.exit(f"{pvd}: no DataSet")
    base = os.path.dirname(pvd)
    times = sorted({float(d.get("timestep")) for d in sets})
    print(f"{pvd}: {len(sets)} files, {len(times)} times from {times[0]:.4g} to {times[-1]:.4g} s")
    for t in (times[0], times[-1]):
        for d in (d for d in sets if float(d.get("timestep")) == t):
            pd = read(os.path.join(base, d.get("file")))
            cells = pd.GetNumberOfVerts() + pd.GetNumberOfLines()
            arrays = []
            for data in (pd.GetPointData(), pd.GetCellData()):
                for k in range(data.GetNumberOfArrays()):
                    a = data.GetArray(k)
                    lo, hi = a.GetRange(-1 if a.GetNumberOfComponents() > 1 else 0)
                    arrays.append(f"{a.GetName()} [{lo:.3g}, {hi:.3g}]")
                    expected = pd.GetNumberOfPoints() if data is pd.GetPointData() else cells
                    if a.GetNumberOfTuples() != expected:
                        sys.exit(f"{d.get('file')}: {a.GetName()} has {a.GetNumberOfTuples()} tuples, not {expected}")
            print(f"  t = {t:.4g} s {d.get('file')}: {pd.GetNumberOfPoints()} points, {cells} cells; {', '.join(arrays)}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/vtk/soilbag_50kpa.pvd")
