# SPDX-License-Identifier: BSD-3-Clause
# slabcast_core: data model, readers, demo scenes, pipeline. Qt Core only (JSON), privately; no Qt GUI; CGAL stays in the few .cpp files
# named *_cgal or delaunay_* below, behind plain functions.
add_library(slabcast_core STATIC
  data/error.cpp
  data/field_stats.cpp
  data/volume.cpp
  data/volume_summary.cpp
  data/boundary_surface.cpp
  data/boundary_hull_cgal.cpp
  data/boundary_alpha_cgal.cpp
  data/memory_budget.cpp
  io/file_buffer.cpp
  io/atomic_file.cpp
  io/text_scanner.cpp
  io/vtk_cell_types.cpp
  io/volume_reader.cpp
  io/codec.cpp
  io/vtk_xml_reader.cpp
  io/vtk_xml_writer.cpp
  io/legacy_vtk_reader.cpp
  io/plot3d_reader.cpp
  io/point_list_reader.cpp
  io/gmsh_reader.cpp
  io/enzo_reader.cpp
  demo/demo_scenes.cpp
  hierarchy/delaunay_3d.cpp
  hierarchy/hierarchy.cpp
  hierarchy/hierarchy_file.cpp
  model/camera.cpp
  model/level_choice.cpp
  model/transfer_function.cpp
  model/transfer_function_io.cpp
  model/scale_ticks.cpp
  model/probe.cpp
  model/session.cpp
  model/preset_export.cpp
  model/visit_color_table.cpp
  pipeline/transform.cpp
  pipeline/slab_slicer.cpp
  pipeline/plane_box_polygon.cpp
  pipeline/slab_mesher.cpp
  pipeline/worker_pool.cpp
  pipeline/frame_pipeline.cpp
  render/image.cpp
  io/exr_writer.cpp
  render/compositor_settings.cpp
  render/cpu_compositor.cpp
  render/frame_export.cpp
  render/frame_attributes.cpp
  reference/tet_mesh.cpp
  reference/reference_renderer.cpp
  reference/image_metrics.cpp
  reference/accuracy_plot.cpp
)
target_include_directories(slabcast_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_core
  PUBLIC glm::glm slabcast_warnings
  PRIVATE CGAL::CGAL TBB::tbb TBB::tbbmalloc ZLIB::ZLIB OpenEXR::OpenEXR ${HDF5_C_LIBRARIES} Qt6::Core)
target_include_directories(slabcast_core PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(slabcast_core PRIVATE ${HDF5_C_DEFINITIONS})
# CGAL's translation units are the heavy ones; keep them optimised but do not let them slow the others.
set_source_files_properties(hierarchy/delaunay_3d.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic"
  COMPILE_DEFINITIONS CGAL_LINKED_WITH_TBB)
set_source_files_properties(data/boundary_hull_cgal.cpp data/boundary_alpha_cgal.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic")
# The per-fragment alpha loop (fastExpm1 over a batch) vectorizes only when its float compares and selects
# may be if-converted, which GCC refuses while it must keep FP exception flags exact: nothing here reads them.
set_source_files_properties(render/cpu_compositor.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

# slabcast_gl: the Qt OpenGL compositor (issue 4); for now the GL context probe it will grow from.
add_library(slabcast_gl STATIC
  render/gl_info.cpp
  render/gl_compositor.cpp
)
qt_add_resources(slabcast_gl "slabcast_shaders"
  PREFIX "/shaders"
  BASE "${PROJECT_SOURCE_DIR}/resources/shaders"
  FILES
    ${PROJECT_SOURCE_DIR}/resources/shaders/slab.vert
    ${PROJECT_SOURCE_DIR}/resources/shaders/slab.frag
    ${PROJECT_SOURCE_DIR}/resources/shaders/lines.vert
    ${PROJECT_SOURCE_DIR}/resources/shaders/lines.frag
    ${PROJECT_SOURCE_DIR}/resources/shaders/boundary.vert
    ${PROJECT_SOURCE_DIR}/resources/shaders/boundary.frag)
target_include_directories(slabcast_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_gl PUBLIC slabcast_core Qt6::Gui Qt6::OpenGL slabcast_warnings)

# slabcast_net: progressive hierarchy loading from files and http(s) URLs (Qt Network).
add_library(slabcast_net STATIC
  net/hierarchy_loader.cpp
  net/hierarchy_loader.h
)
set_target_properties(slabcast_net PROPERTIES AUTOMOC ON)
target_include_directories(slabcast_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_net PUBLIC slabcast_core Qt6::Core Qt6::Network Qt6::Concurrent slabcast_warnings)
