# SPDX-License-Identifier: BSD-3-Clause
"""Renders the data, camera and transfer function that reference_renderer_test's DumpForParaViewComparison
wrote with ParaView's 'Projected tetra' mapper and reports its difference from Slabcast's exact reference.
Not built or run by CMake (ParaView is not a dependency). Run:

  SLABCAST_PARAVIEW_DUMP=/tmp/pv build/tests/reference_renderer_test --gtest_filter=*DumpForParaView*
  xvfb-run -a -s "-screen 0 1280x1024x24" pvpython --dr --force-offscreen-rendering \
      tests/interop/paraview_projected_tetra.py /tmp/pv [mapper]

Both images are compared over a black background (the reference's premultiplied colour), in 0..255 units.
"""
import json
import os
import sys

import numpy as np
import paraview.simple as pvs

pvs._DisableFirstRenderCameraReset()
folder = sys.argv[1]
mapper = sys.argv[2] if len(sys.argv) > 2 else 'Projected tetra'
cfg = json.load(open(os.path.join(folder, 'config.json')))
w, h = cfg['width'], cfg['height']

data = cfg['data']
reader = pvs.LegacyVTKReader(FileNames=[data]) if data.endswith('.vtk') else pvs.XMLUnstructuredGridReader(FileName=[data])
view = pvs.CreateView('RenderView')
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [0.0, 0.0, 0.0]
display = pvs.Show(reader, view)
pvs.ColorBy(display, ('POINTS', cfg['field']))
display.SetRepresentationType('Volume')
display.SelectMapper = mapper
lut = pvs.GetColorTransferFunction(cfg['field'])
pwf = pvs.GetOpacityTransferFunction(cfg['field'])
lut.AutomaticRescaleRangeMode = 'Never'
lut.ColorSpace = 'RGB'
lut.Discretize = 0
lut.RGBPoints = cfg['rgbPoints']
pwf.Points = cfg['points']
display.ScalarOpacityUnitDistance = cfg['unitDistance']
view.CameraPosition = cfg['position']
view.CameraFocalPoint = cfg['focalPoint']
view.CameraViewUp = cfg['viewUp']
view.CameraViewAngle = cfg['viewAngle']
view.CameraParallelProjection = 0
view.ViewSize = [w, h]
png = os.path.join(folder, 'paraview.png')
pvs.SaveScreenshot(png, view, ImageResolution=[w, h])

from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkPNGReader()
r.SetFileName(png)
r.Update()
img = r.GetOutput()
nx, ny, _ = img.GetDimensions()
comps = img.GetPointData().GetScalars().GetNumberOfComponents()
pv = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(ny, nx, comps)[::-1, :, :3].astype(np.float64)
ref = np.fromfile(os.path.join(folder, 'reference.rgba'), dtype=np.float32).reshape(h, w, 4)[:, :, :3].astype(np.float64)
ref255 = np.clip(ref, 0.0, 1.0) * 255.0
diff = pv - ref255
rmse = float(np.sqrt(np.mean(diff ** 2)))
covered = ref.sum(axis=2) > 1e-4
rmse_in = float(np.sqrt(np.mean(diff[covered] ** 2))) if covered.any() else 0.0
print('mapper %s, %dx%d: RMSE %.3f/255 over all pixels, %.3f/255 over the %d covered pixels, max %.1f/255, '
      'mean reference %.2f, mean ParaView %.2f' % (mapper, w, h, rmse, rmse_in, int(covered.sum()), float(np.abs(diff).max()),
                                                  float(ref255.mean()), float(pv.mean())))
