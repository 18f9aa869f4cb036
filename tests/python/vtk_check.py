"""VTK's own reader on swirl's PolyData: reads every file of a `.pvd` collection with
vtkXMLPolyDataReader and prints, per file, what VTK sees as JSON: the time the collection gives
it, the numbers of points, vertices and polygons, each polygon's area and perimeter computed by
VTK from its points (vtkCellSizeFilter; the perimeter summed over the polygon's edges), and every
point and cell data array. Floats are printed with repr, so they round-trip."""
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def arrays(data):
    out = {}
    for k in range(data.GetNumberOfArrays()):
        a = data.GetArray(k)
        out[a.GetName()] = [float(x) for x in vtk_to_numpy(a).ravel()]
    return out


def read(path, time):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK reports error {r.GetErrorCode()}")
    pd = r.GetOutput()
    sizes = vtk.vtkCellSizeFilter()
    sizes.SetInputData(pd)
    sizes.SetComputeArea(True)
    sizes.Update()
    area = vtk_to_numpy(sizes.GetOutput().GetCellData().GetArray("Area"))
    polys, perimeters = [], []
    for c in range(pd.GetNumberOfCells()):
        cell = pd.GetCell(c)
        if cell.GetCellType() != vtk.VTK_POLYGON:
            continue
        pts = cell.GetPoints()
        n = pts.GetNumberOfPoints()
        p = 0.0
        for k in range(n):
            a, b = pts.GetPoint(k), pts.GetPoint((k + 1) % n)
            p += math.hypot(b[0] - a[0], b[1] - a[1])
        polys.append(float(area[c]))
        perimeters.append(p)
    return {
        "time": time,
        "points": pd.GetNumberOfPoints(),
        "verts": pd.GetNumberOfVerts(),
        "polys": pd.GetNumberOfPolys(),
        "vtk_area": polys,
        "vtk_perimeter": perimeters,
        "point_data": arrays(pd.GetPointData()),
        "cell_data": arrays(pd.GetCellData()),
    }


def main():
    pvd = sys.argv[1]
    base = os.path.dirname(pvd)
    out = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        out.append(read(os.path.join(base, ds.get("file")), float(ds.get("timestep"))))
    json.dump(out, sys.stdout)


main()
