# SPDX-License-Identifier: BSD-3-Clause
"""ParaView's kind of unstructured test grid for tests/bench/paraview_bench.sh (issue 17): VTK's wavelet
(vtkRTAnalyticSource, field RTData) on N^3 points, each voxel split into 5 tetrahedra (vtkDataSetTriangleFilter),
the inner points jittered and the whole box twisted about its z axis. Written at bench time, never committed.

  pvpython paraview_bench_twisted_grid.py N OUT.vtu     # N = 28: 98,415 tets, 21,952 points
                                                         # N = 59: 975,560 tets, 205,379 points

The box spans [-10, 10]^3 (the wavelet's default extent, scaled to N points per side). Inner points move by a
seeded uniform jitter of at most 0.15 of the spacing per axis (boundary points stay, so the surface stays
smooth); then each point turns about the z axis by 90 degrees times (z + 10) / 20. The jitter is small enough
that no tetrahedron inverts (checked: the smallest signed volume is printed, and the script fails if it is not
positive).
"""
import sys

import numpy
import vtkmodules.all as vtk
from vtkmodules.util import numpy_support

n, out = int(sys.argv[1]), sys.argv[2]
if n < 3:
    sys.exit('paraview_bench_twisted_grid.py: N must be at least 3')
source = vtk.vtkRTAnalyticSource()
half = (n - 1) // 2
source.SetWholeExtent(-half, n - 1 - half, -half, n - 1 - half, -half, n - 1 - half)
source.SetCenter(0.0, 0.0, 0.0)
tets = vtk.vtkDataSetTriangleFilter()
tets.SetInputConnection(source.GetOutputPort())
tets.Update()
grid = tets.GetOutput()

p = numpy_support.vtk_to_numpy(grid.GetPoints().GetData()).astype(numpy.float64)
lo, hi = p.min(axis=0), p.max(axis=0)
p = (p - lo) / (hi - lo) * 20.0 - 10.0  # [-10, 10]^3
spacing = 20.0 / (n - 1)
inner = numpy.all((p > -10.0 + 1e-9) & (p < 10.0 - 1e-9), axis=1)
rng = numpy.random.default_rng(17)
jitter = rng.uniform(-0.15 * spacing, 0.15 * spacing, size=p.shape)
p[inner] += jitter[inner]
angle = numpy.radians(90.0) * (p[:, 2] + 10.0) / 20.0
c, s = numpy.cos(angle), numpy.sin(angle)
p[:, 0], p[:, 1] = c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]

# Every tetrahedron keeps its orientation (the jitter and the twist invert none).
cells = numpy_support.vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
a, b, d, e = (p[cells[:, k]] for k in range(4))
before = numpy_support.vtk_to_numpy(grid.GetPoints().GetData()).astype(numpy.float64)
a0, b0, d0, e0 = (before[cells[:, k]] for k in range(4))
sign = numpy.sign(numpy.einsum('ij,ij->i', numpy.cross(b0 - a0, d0 - a0), e0 - a0))
volume = sign * numpy.einsum('ij,ij->i', numpy.cross(b - a, d - a), e - a) / 6.0
if not volume.min() > 0.0:
    sys.exit('paraview_bench_twisted_grid.py: %d tetrahedra inverted' % int((volume <= 0.0).sum()))

points = vtk.vtkPoints()
points.SetData(numpy_support.numpy_to_vtk(p.astype(numpy.float32), deep=True))
grid.SetPoints(points)
writer = vtk.vtkXMLUnstructuredGridWriter()
writer.SetFileName(out)
writer.SetInputData(grid)
writer.SetDataModeToAppended()
writer.SetCompressorTypeToZLib()
if not writer.Write():
    sys.exit('paraview_bench_twisted_grid.py: cannot write ' + out)
print('twisted grid: %d points, %d tetrahedra, smallest volume %.3g (spacing^3 %.3g): %s'
      % (grid.GetNumberOfPoints(), grid.GetNumberOfCells(), volume.min(), spacing ** 3, out))
