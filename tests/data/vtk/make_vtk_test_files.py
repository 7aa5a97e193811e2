#!/usr/bin/python3
"""Writes the small VTK test files of this folder with VTK itself (Debian's python3-vtk9).

Run it with /usr/bin/python3 (the interpreter Debian's VTK is built for). The tests do
not need VTK: the files are committed. The mesh is mixed on purpose; photic's readers
must turn it into 18 tets of total volume 2.75:
  points  i + 3j + 6k  for the 3x2x2 lattice x in {0,1,2}, y, z in {0,1} (points 0-11),
          12 = (0.5, 0.5, 1.5), 13 = (1.5, 0, 2), 14 = (1.5, 1, 2), 15 = (-0.5, 0.5, 0.5)
  cells   hexahedron on [0,1]^3 (6 tets, volume 1), voxel on [1,2]x[0,1]^2 (6 tets, 1),
          pyramid on the top of the hexahedron up to 12 (2 tets, 1/6),
          wedge on the top of the voxel up to 13, 14 (3 tets, 1/2),
          tetra 0 3 9 15 (1 tet, 1/12), and a triangle, a line and a vertex (ignored).
  point data  scalars s = x + 2y + 3z (SCALARS), vectors v = (x, y, z) (VECTORS),
              "temperature" = 100 + x (a FIELD array in legacy files), "labels" (strings)
  cell data   "cellId"; field data "TimeValue".
"""
import vtk

pts = [(i, j, k) for k in (0, 1) for j in (0, 1) for i in (0, 1, 2)]
pts += [(0.5, 0.5, 1.5), (1.5, 0, 2), (1.5, 1, 2), (-0.5, 0.5, 0.5)]


def idx(i, j, k):
    return i + 3 * j + 6 * k


cells = [
    (vtk.VTK_HEXAHEDRON, [idx(0, 0, 0), idx(1, 0, 0), idx(1, 1, 0), idx(0, 1, 0),
                          idx(0, 0, 1), idx(1, 0, 1), idx(1, 1, 1), idx(0, 1, 1)]),
    (vtk.VTK_VOXEL, [idx(1, 0, 0), idx(2, 0, 0), idx(1, 1, 0), idx(2, 1, 0),
                     idx(1, 0, 1), idx(2, 0, 1), idx(1, 1, 1), idx(2, 1, 1)]),
    (vtk.VTK_PYRAMID, [idx(0, 0, 1), idx(1, 0, 1), idx(1, 1, 1), idx(0, 1, 1), 12]),
    (vtk.VTK_WEDGE, [idx(1, 0, 1), idx(2, 0, 1), 13, idx(1, 1, 1), idx(2, 1, 1), 14]),
    (vtk.VTK_TETRA, [0, 3, 9, 15]),
    (vtk.VTK_TRIANGLE, [0, 1, 4]),
    (vtk.VTK_LINE, [0, 1]),
    (vtk.VTK_VERTEX, [5]),
]

grid = vtk.vtkUnstructuredGrid()
points = vtk.vtkPoints()
points.SetDataTypeToDouble()
for p in pts:
    points.InsertNextPoint(p)
grid.SetPoints(points)
for t, ids in cells:
    grid.InsertNextCell(t, len(ids), ids)

s = vtk.vtkDoubleArray(); s.SetName("s")
v = vtk.vtkFloatArray(); v.SetName("v"); v.SetNumberOfComponents(3)
temp = vtk.vtkDoubleArray(); temp.SetName("temperature")
labels = vtk.vtkStringArray(); labels.SetName("labels")
for x, y, z in pts:
    s.InsertNextValue(x + 2 * y + 3 * z)
    v.InsertNextTuple3(x, y, z)
    temp.InsertNextValue(100 + x)
    labels.InsertNextValue("p %g" % x)
grid.GetPointData().SetScalars(s)
grid.GetPointData().SetVectors(v)
grid.GetPointData().AddArray(temp)
grid.GetPointData().AddArray(labels)
cid = vtk.vtkIntArray(); cid.SetName("cellId")
for c in range(len(cells)):
    cid.InsertNextValue(c)
grid.GetCellData().AddArray(cid)
tv = vtk.vtkDoubleArray(); tv.SetName("TimeValue"); tv.InsertNextValue(1.5)
grid.GetFieldData().AddArray(tv)


def legacy(name, binary, version):
    w = vtk.vtkUnstructuredGridWriter()
    w.SetFileName(name)
    w.SetInputData(grid)
    w.SetFileVersion(version)
    if binary:
        w.SetFileTypeToBinary()
    else:
        w.SetFileTypeToASCII()
    w.Write()


legacy("mixed_42_ascii.vtk", False, 42)
legacy("mixed_42_binary.vtk", True, 42)
legacy("mixed_51_ascii.vtk", False, 51)
legacy("mixed_51_binary.vtk", True, 51)


def xml(name, mode, compress=False, header64=True, big=False, id32=False, encode=False):
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(name)
    w.SetInputData(grid)
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary,
     "appended": w.SetDataModeToAppended}[mode]()
    if compress:
        w.SetCompressorTypeToZLib()
        w.SetBlockSize(64)  # several blocks even for this small mesh
    else:
        w.SetCompressorTypeToNone()
    if header64:
        w.SetHeaderTypeToUInt64()
    else:
        w.SetHeaderTypeToUInt32()
    if big:
        w.SetByteOrderToBigEndian()
    else:
        w.SetByteOrderToLittleEndian()
    if id32:
        w.SetIdTypeToInt32()
    w.SetEncodeAppendedData(encode)
    w.Write()


xml("mixed_ascii.vtu", "ascii")
xml("mixed_base64.vtu", "binary")
xml("mixed_base64_zlib.vtu", "binary", compress=True)
xml("mixed_appended.vtu", "appended")
xml("mixed_appended_zlib.vtu", "appended", compress=True)
xml("mixed_appended_base64.vtu", "appended", encode=True)
xml("mixed_appended_base64_zlib_uint32.vtu", "appended", compress=True, header64=False, encode=True)
xml("mixed_appended_uint32_bigendian_int32.vtu", "appended", header64=False, big=True, id32=True)
xml("mixed_base64_zlib_uint32_bigendian.vtu", "binary", compress=True, header64=False, big=True)
