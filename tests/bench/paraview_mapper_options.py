# SPDX-License-Identifier: BSD-3-Clause
"""The options measured for the exported ParaView script's choice of mapper (tests/bench/README.md, "Which
ParaView mapper"): renders a Slabcast session's view with one ParaView 5.11 volume mapper and one way of
handling the mesh, for comparison with `slabcast-cli reference SESSION --float` (tests/interop/compare_images).

  pvpython --dr --force-offscreen-rendering paraview_mapper_options.py SESSION.slabcast PRESET.json \
      CAMERA.pvcc MAPPER MODE OUT.png

PRESET.json and CAMERA.pvcc are what `slabcast-cli export-presets SESSION --to paraview` wrote. MAPPER:
'Projected tetra', 'Bunyk ray cast', ... MODE: plain; drop:K (drop every tetrahedron whose longest edge is
over K times the median); drop:K:flat (only those that are also flat: volume under 1% of a regular
tetrahedron of that edge); ortho (the session's camera made orthographic: another view). The log-scale flag
is set from the session (ApplyPreset drops it).
"""
import json
import sys
import time

import paraview.simple as pv
from paraview import servermanager

pv._DisableFirstRenderCameraReset()
session_path, preset_path, camera_path, mapper, mode, png = sys.argv[1:7]
session = json.load(open(session_path))
field = session['data']['field']
width, height = session['render']['size']
data = pv.OpenDataFile(session['data']['file'])
data.UpdatePipeline()
if data.GetDataInformation().GetNumberOfCells() == 0:
    data = pv.Delaunay3D(Input=data)
if mode.startswith('drop'):
    parts = mode.split(':')
    f = pv.ProgrammableFilter(Input=data)
    f.Script = r'''
import numpy as np
inp = inputs[0]
conn = np.asarray(inp.Cells).reshape(-1, 5)[:, 1:]  # tetrahedra only
p = np.asarray(inp.Points, dtype=np.float64)
a, b, c, d = (p[conn[:, i]] for i in range(4))
longest = np.max([np.linalg.norm(u - v, axis=1) for u, v in ((a, b), (b, c), (c, a), (a, d), (b, d), (c, d))], axis=0)
volume = np.abs(np.einsum('ij,ij->i', b - a, np.cross(c - a, d - a))) / 6
drop = longest > @K@ * np.median(longest)
if @FLAT@:
    drop &= volume < 0.01 * longest ** 3 / (6 * 2 ** 0.5)
output.ShallowCopy(inp.VTKObject)
output.CellData.append((~drop).astype(np.uint8), 'keep')
print('dropped %d of %d tetrahedra; longest edge %.1f x the median' % (drop.sum(), len(drop), longest.max() / np.median(longest)))
'''.replace('@K@', parts[1]).replace('@FLAT@', str(len(parts) > 2 and parts[2] == 'flat'))
    data = pv.Threshold(Input=f, Scalars=['CELLS', 'keep'], LowerThreshold=0.5, UpperThreshold=1.5)
view = pv.CreateView('RenderView')
view.ViewSize = [width, height]
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = session['render']['background']
display = pv.Show(data, view)
pv.ColorBy(display, ('POINTS', field))
display.SetRepresentationType('Volume')
display.SelectMapper = mapper
pv.ImportPresets(preset_path)
name = json.load(open(preset_path))[0]['Name']
lut = pv.GetColorTransferFunction(field)
pwf = pv.GetOpacityTransferFunction(field)
lut.AutomaticRescaleRangeMode = 'Never'
lut.ApplyPreset(name, False)
pwf.ApplyPreset(name, False)
log_scale = int(session['transferFunction'].get('scale', 'linear') == 'log')
lut.UseLogScale = log_scale
pwf.UseLogScale = log_scale
display.ScalarOpacityUnitDistance = session['transferFunction']['unitDistance']
reader = servermanager.vtkSMCameraConfigurationReader()
reader.SetRenderViewProxy(view.SMProxy)
reader.ReadConfiguration(camera_path)
if mode == 'ortho':
    view.CameraParallelProjection = 1
t0 = time.perf_counter()
pv.Render(view)
print('%s, %s: first render %.2f s' % (mapper, mode, time.perf_counter() - t0))
pv.SaveScreenshot(png, view, ImageResolution=[width, height])
