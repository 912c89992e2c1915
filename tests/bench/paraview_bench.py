# SPDX-License-Identifier: BSD-3-Clause
"""ParaView's side of tests/bench/paraview_bench.sh: times one volume mapper of ParaView on a Slabcast
session's data, camera and transfer function, and saves its picture of the session's view.

  pvpython --dr --force-offscreen-rendering paraview_bench.py SESSION.slabcast PRESET.json CAMERA.pvcc \
      MAPPER FRAMES OUT.png OUT.json

SESSION is what `slabcast-cli render ... --save-session` wrote (data file, field, scale, unit distance,
background, size); PRESET.json and CAMERA.pvcc are what `slabcast-cli export-presets SESSION --to paraview` wrote from it
(the same files the interop test renders). MAPPER is a value of the volume representation's SelectMapper
('Projected tetra', 'Bunyk ray cast', ...).

Timing (wall clock, time.perf_counter): the file is read first (`read_s`, not in any render); `first` is
the first pv.Render() of the view, which builds the volume representation, initialises the mapper and
uploads the data; then FRAMES new views, each a camera azimuth of 360/FRAMES degrees about the focal point
followed by pv.Render() and the render window's WaitForCompletion() (glFinish: llvmpipe draws lazily, so a
frame is done only when the driver has finished it). VTK's own timer of the renderer
(vtkRenderer::GetLastRenderTimeInSeconds, the time VTK measured around its last render of the props) is
recorded beside each frame as a cross-check. The picture is taken last, from the .pvcc camera.
"""
import json
import sys
import time

import paraview.simple as pv
from paraview import servermanager

pv._DisableFirstRenderCameraReset()  # otherwise the first Render() resets the camera

session_path, preset_path, camera_path, mapper, frames, png_path, json_path = sys.argv[1:8]
frames = int(frames)
session = json.load(open(session_path))
preset_name = json.load(open(preset_path))[0]['Name']
field = session['data']['field']
width, height = session['render']['size']

t0 = time.perf_counter()
data = pv.OpenDataFile(session['data']['file'])
data.UpdatePipeline()  # the file is read here, outside every timed render
read = time.perf_counter() - t0
view = pv.CreateView('RenderView')
view.ViewSize = [width, height]
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = session['render']['background']
display = pv.Show(data, view)
pv.ColorBy(display, ('POINTS', field))
display.SetRepresentationType('Volume')
available = display.GetProperty('SelectMapper').Available
if mapper not in available:  # ParaView would take any string silently
    sys.exit('ParaView has no volume mapper %r (it has %s)' % (mapper, ', '.join(available)))
display.SelectMapper = mapper
pv.ImportPresets(preset_path)
lut = pv.GetColorTransferFunction(field)
pwf = pv.GetOpacityTransferFunction(field)
lut.AutomaticRescaleRangeMode = 'Never'
lut.ApplyPreset(preset_name, False)
pwf.ApplyPreset(preset_name, False)
# ApplyPreset in 5.11 does not carry the preset's log-scale flag (the marschner-lobb scene's default is log
# scale: without this ParaView rendered a linear function). Set it from the session, as the exported script does.
log_scale = int(session['transferFunction'].get('scale', 'linear') == 'log')
lut.UseLogScale = log_scale
pwf.UseLogScale = log_scale
display.ScalarOpacityUnitDistance = session['transferFunction']['unitDistance']


def load_camera():
    reader = servermanager.vtkSMCameraConfigurationReader()
    reader.SetRenderViewProxy(view.SMProxy)
    if not reader.ReadConfiguration(camera_path):
        sys.exit('cannot read the camera ' + camera_path)


load_camera()
render_window = view.GetRenderWindow()
renderer = view.GetRenderer()


def timed_render():
    t0 = time.perf_counter()
    pv.Render(view)
    render_window.WaitForCompletion()
    return time.perf_counter() - t0, renderer.GetLastRenderTimeInSeconds()


first, first_vtk = timed_render()
camera = view.GetActiveCamera()
times, vtk_times = [], []
for _ in range(frames):
    camera.Azimuth(360.0 / frames)
    wall, own = timed_render()
    times.append(wall)
    vtk_times.append(own)
load_camera()
pv.Render(view)
pv.SaveScreenshot(png_path, view, ImageResolution=[width, height])

info = data.GetDataInformation()
result = {
    'version': servermanager.vtkSMProxyManager.GetParaViewSourceVersion(),
    'mapper': mapper,
    'log_scale': bool(log_scale),
    'cells': info.GetNumberOfCells(),
    'points': info.GetNumberOfPoints(),
    'read_s': read,
    'first_s': first,
    'first_vtk_s': first_vtk,
    'frames_s': times,
    'frames_vtk_s': vtk_times,
    'png': png_path,
    'gl': [line.strip() for line in render_window.ReportCapabilities().splitlines()
           if line.strip().startswith(('OpenGL renderer string', 'OpenGL version string'))],
}
with open(json_path, 'w') as f:
    json.dump(result, f, indent=1)
print('%s: first render %.3f s, new views %s s' % (mapper, first, ' '.join('%.3f' % t for t in times)))
