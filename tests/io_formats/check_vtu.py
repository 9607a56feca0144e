"""Reads a .vtu with VTK's own reader and prints what vtu_writer_test.cc compares.

Usage: /usr/bin/python3 check_vtu.py FILE.vtu ARRAY...
Output lines: "points N", "cells E", "p x y z" per point (repr floats), "c type n0 n1 ..." per
cell, "cell_array NAME v0 v1 ..." and "point_array NAME v0 v1 ..." for each requested name.
Exit status 2 when VTK is not installed (the test skips), 1 when the file cannot be read.
"""
import sys

try:
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
except ImportError:
    sys.exit(2)

reader = vtkXMLUnstructuredGridReader()
reader.SetFileName(sys.argv[1])
reader.Update()
grid = reader.GetOutput()
if grid is None or reader.GetErrorCode() != 0:
    sys.exit(1)
print("points", grid.GetNumberOfPoints())
print("cells", grid.GetNumberOfCells())
for i in range(grid.GetNumberOfPoints()):
    print("p", *(repr(v) for v in grid.GetPoint(i)))
for c in range(grid.GetNumberOfCells()):
    ids = grid.GetCell(c).GetPointIds()
    print("c", grid.GetCellType(c), *(ids.GetId(k) for k in range(ids.GetNumberOfIds())))
for name in sys.argv[2:]:
    for kind, data in (("cell_array", grid.GetCellData()), ("point_array", grid.GetPointData())):
        array = data.GetArray(name)
        if array is not None:
            print(kind, name, *(repr(array.GetValue(k)) for k in range(array.GetNumberOfTuples())))
