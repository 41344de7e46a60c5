#!/usr/bin/env pvpython
"""Reads a VTK series written by `--vtk` with ParaView's own readers.

    pvpython scripts/check_paraview.py out/vtk/soilbag_50kpa.pvd
    pvpython scripts/check_paraview.py bin/box.pvd --against ascii/box.pvd

NAME.pvd is the collection of all four parts; beside it are NAME_disks.pvd, NAME_bonds.pvd,
NAME_contacts.pvd and NAME_walls.pvd. Each per-part collection is opened with
paraview.simple.OpenDataFile (the PVD reader) and stepped through its times (all of them,
or 20 spread over the run when there are more): each step must be PolyData with the
points, cells and arrays its part has, an array's tuples must match the points or cells,
and the field data's TimeValue must be the step's time. The collection of all parts must
open as a multiblock dataset of four blocks. With --against, a second series of the same
run (e.g. written with --vtk-format ascii) is read the same way and every array must hold
the same numbers. Prints a PASS or FAIL line per check and exits 1 on a failure; says
SKIP and exits 0 where paraview.simple cannot be imported (not run with pvpython).
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

try:
    from paraview import simple, servermanager
except ImportError:
    print("SKIP: paraview.simple not found (run this with pvpython; Debian's package paraview)")
    sys.exit(0)

PARTS = ["disks", "bonds", "contacts", "walls"]
# What each part must have: vertices or lines, and its point or cell arrays.
EXPECTED = {
    "disks": ("verts", ["id", "radius", "velocity", "rotation", "angular_velocity", "group", "force"]),
    "bonds": ("lines", ["bond", "normal_force", "shear_force", "tension", "broken"]),
    "contacts": ("lines", ["normal_force", "shear_force", "normal", "force", "wall"]),
    "walls": ("lines", ["wall", "stress"]),
}
VECTORS = {"velocity", "force", "normal"}
MAX_STEPS = 20

results = []


def check(ok, what):
    results.append(bool(ok))
    print(f"{'PASS' if ok else 'FAIL'}: {what}")
    return ok


def pvd_entries(path):
    """(time, file) of each DataSet of a .pvd collection, read as plain XML."""
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.findall("./Collection/DataSet")]


def part_pvd(pvd, part):
    return pvd[: -len(".pvd")] + f"_{part}.pvd"


def arrays(data):
    """Every point and cell array of a vtkPolyData: name -> (components, list of numbers)."""
    out = {}
    for where in (data.GetPointData(), data.GetCellData()):
        for k in range(where.GetNumberOfArrays()):
            a = where.GetArray(k)
            c = a.GetNumberOfComponents()
            out[a.GetName()] = (c, [a.GetComponent(t, j) for t in range(a.GetNumberOfTuples()) for j in range(c)])
    return out


def points(data):
    return [x for k in range(data.GetNumberOfPoints()) for x in data.GetPoint(k)]


def same(a, b):
    """Largest difference between two lists of numbers, relative to 1 or their size."""
    if len(a) != len(b):
        return float("inf")
    return max((abs(x - y) / max(1.0, abs(x), abs(y)) for x, y in zip(a, b)), default=0.0)


def steps(times):
    if len(times) <= MAX_STEPS:
        return list(range(len(times)))
    return sorted({round(k * (len(times) - 1) / (MAX_STEPS - 1)) for k in range(MAX_STEPS)})


def open_part(path):
    src = simple.OpenDataFile(path)
    if src is None:
        return None, []
    return src, list(src.TimestepValues) if src.TimestepValues else []


def fetch(src, t):
    src.UpdatePipeline(t)
    return servermanager.Fetch(src)


def check_part(pvd, part, against):
    path = part_pvd(pvd, part)
    name = os.path.basename(path)
    if not check(os.path.isfile(path), f"{name} exists"):
        return
    entries = pvd_entries(path)
    src, times = open_part(path)
    if not check(src is not None, f"{name} opens with OpenDataFile ({src.GetXMLName() if src else 'no reader'})"):
        return
    listed = [t for t, _ in entries]
    check(len(times) == len(listed) and same(times, listed) < 1e-12,
          f"{name}: ParaView sees {len(times)} time steps, the file lists {len(listed)}")
    ref = None
    if against:
        ref, ref_times = open_part(part_pvd(against, part))
        check(ref is not None and same(ref_times, times) < 1e-12, f"{name}: the reference has the same times")
    cells_kind, names = EXPECTED[part]
    counts = set()
    for k in steps(times):
        t = times[k]
        d = fetch(src, t)
        at = f"{name} t={t:.6g} s ({entries[k][1]})"
        if not check(d is not None and d.IsA("vtkPolyData"), f"{at}: PolyData"):
            continue
        n, verts, lines = d.GetNumberOfPoints(), d.GetNumberOfVerts(), d.GetNumberOfLines()
        cells = verts + lines
        a = arrays(d)
        ok = (verts == n and lines == 0) if cells_kind == "verts" else (verts == 0 and 2 * lines == n)
        tuples = all(len(v) == c * (n if name_in_points(d, key) else cells) for key, (c, v) in a.items())
        comps = all(a[key][0] == (3 if key in VECTORS else 1) for key in names if key in a)
        tv = d.GetFieldData().GetArray("TimeValue")
        check(ok and set(names) <= set(a) and tuples and comps,
              f"{at}: {n} points, {verts} verts, {lines} lines, arrays {sorted(a)}")
        check(tv is not None and abs(tv.GetValue(0) - t) <= 1e-12 * max(1.0, abs(t)), f"{at}: TimeValue is the step's time")
        if part == "disks":
            counts.add(n)
            r = a["radius"][1]
            check(n > 0 and min(r) > 0.0, f"{at}: {n} disks, radius {min(r):.4g} to {max(r):.4g} m")
        if ref is not None:
            e = fetch(ref, t)
            b = arrays(e)
            diffs = {key: same(a[key][1], b[key][1]) for key in a if key in b}
            worst = max(diffs.values(), default=0.0)
            check(set(a) == set(b) and same(points(d), points(e)) <= 1e-15 and worst <= 1e-15,
                  f"{at}: the same {len(a)} arrays and points as the reference (largest relative difference {worst:.1e})")
    if part == "disks":
        check(len(counts) == 1, f"{name}: the number of disks stays {sorted(counts)}")
        check_glyphs(src, times[-1], name)


def check_glyphs(disks, t, name):
    """docs/USAGE.md's recipe: a Glyph filter straight on the disks, a circle of radius `radius`
    around each."""
    g = simple.Glyph(Input=disks, GlyphType="2D Glyph")
    g.GlyphType.GlyphType = "Circle"
    g.ScaleArray = ["POINTS", "radius"]
    g.ScaleFactor = 2.0
    g.GlyphMode = "All Points"
    d, circles = fetch(disks, t), fetch(g, t)
    r = arrays(d)["radius"][1]
    xs = [d.GetPoint(k)[0] for k in range(d.GetNumberOfPoints())]
    lo, hi = min(x - q for x, q in zip(xs, r)), max(x + q for x, q in zip(xs, r))
    b = circles.GetBounds()
    # The Glyph filter writes its points as float32: a bound is right to a few units in the
    # last place of float32 at the size of the coordinates (2**-23 relative), not to 1e-9 m.
    tol = 4 * 2.0**-23 * max(abs(lo), abs(hi), max(r))
    check(circles.GetNumberOfCells() == len(xs) and abs(b[0] - lo) <= tol and abs(b[1] - hi) <= tol,
          f"{name}: Glyph (2D circle, scale by radius, factor 2) draws {circles.GetNumberOfCells()} circles"
          f" spanning x {b[0]:.6g} to {b[1]:.6g} m, the disks' edges {lo:.6g} to {hi:.6g} m"
          f" (to {tol:.1e} m, float32)")


def name_in_points(d, key):
    return d.GetPointData().GetArray(key) is not None


def check_all_parts(pvd):
    name = os.path.basename(pvd)
    src, times = open_part(pvd)
    if not check(src is not None, f"{name} opens with OpenDataFile"):
        return
    d = fetch(src, times[-1] if times else 0.0)
    blocks = d.GetNumberOfBlocks() if d is not None and d.IsA("vtkMultiBlockDataSet") else 0
    check(blocks == len(PARTS), f"{name}: a multiblock dataset of {blocks} blocks, one per part, {len(times)} time steps")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("pvd", help="NAME.pvd, the collection of all parts")
    p.add_argument("--against", help="a second series of the same run to compare with")
    args = p.parse_args()
    for part in PARTS:
        check_part(args.pvd, part, args.against)
    check_all_parts(args.pvd)
    failed = results.count(False)
    print(f"paraview: {results.count(True)} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
