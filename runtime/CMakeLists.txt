# Geometry kernels. polygons.cpp and polygon_union.cpp are the only files that
# include CGAL.
add_library(sg_geometry STATIC
  geometry/geometry.cpp
  geometry/footprint_ops.cpp
  geometry/polygons.cpp
  geometry/polygon_union.cpp
  geometry/scatter.cpp
  geometry/primitives.cpp
  geometry/scope_ops.cpp
  geometry/uv_ops.cpp)
target_include_directories(sg_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_geometry PRIVATE CGAL::CGAL)
# CGAL's arrangement iterators (behind Polygon_set_2) cast a DCEL face to its
# derived type in a way UBSan's vptr check cannot follow, a false positive
# CGAL knows (CGAL/cgal#5241, #7484, #9140); the file is checked for
# everything else.
if(SPLITGRAM_SANITIZE MATCHES "undefined")
  set_source_files_properties(geometry/polygon_union.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()

# The JIT: jit_plan.cpp decides what native code takes; jit_llvm.cpp, the only
# file that includes LLVM, compiles it (jit_none.cpp without LLVM).
if(SPLITGRAM_WITH_LLVM)
  add_library(sg_jit STATIC jit/jit_plan.cpp jit/jit_llvm.cpp)
  target_include_directories(sg_jit SYSTEM PRIVATE ${LLVM_INCLUDE_DIRS})
  separate_arguments(SG_LLVM_DEFINITIONS NATIVE_COMMAND ${LLVM_DEFINITIONS})
  target_compile_definitions(sg_jit PRIVATE ${SG_LLVM_DEFINITIONS})
  target_link_libraries(sg_jit PRIVATE LLVM)
else()
  add_library(sg_jit STATIC jit/jit_plan.cpp jit/jit_none.cpp)
endif()
target_include_directories(sg_jit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_jit PUBLIC sg_compiler fmt::fmt)

add_library(sg_runtime STATIC
  interp/derive.cpp
  interp/worker.cpp
  interp/native.cpp
  ops/dispatch.cpp
  ops/split.cpp
  ops/comp.cpp
  ops/setback.cpp
  ops/scatter.cpp
  ops/transforms.cpp
  ops/geometry.cpp
  ops/roofs.cpp
  ops/insert.cpp
  ops/material.cpp
  ops/state.cpp
  interp/shape_builtins.cpp
  interp/tables.cpp
  interp/start.cpp
  interp/lots_geojson.cpp
  interp/assets.cpp
  interp/work_pool.cpp
  city/cityjson.cpp
  city/from_mesh.cpp
  mesh/mesh.cpp
  mesh/texture.cpp
  export/export.cpp
  export/obj_writer.cpp
  export/text_format.cpp)
# Textures are decoded with stb (Debian's libstb holds its code).
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(sg_runtime
  PUBLIC sg_compiler sg_geometry sg_jit fmt::fmt Threads::Threads
  PRIVATE assimp::assimp TinyGLTF::TinyGLTF PkgConfig::STB)

# Previews: Embree ray casting and stb's PNG writer.
find_package(embree 3 REQUIRED)
add_library(sg_render STATIC render/render.cpp)
target_link_libraries(sg_render PUBLIC sg_runtime PRIVATE embree PkgConfig::STB)

# Mesh distances for round trips: CGAL's AABB tree, only in compare.cpp.
add_library(sg_compare STATIC compare/compare.cpp compare/cloud_compare.cpp)
target_include_directories(sg_compare PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_compare PUBLIC fmt::fmt Threads::Threads sg_points PRIVATE CGAL::CGAL sg_runtime)

# Point clouds: PLY, XYZ and PTS by hand, PCD and the k-d tree through PCL
# (points_pcd.cpp and point_index.cpp are the only runtime files that include it).
add_library(sg_points STATIC
  points/points_io.cpp
  points/points_pcd.cpp
  points/point_index.cpp
  points/splats.cpp)
target_include_directories(sg_points PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(sg_points SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sg_points PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(sg_points PUBLIC fmt::fmt sg_runtime PRIVATE ${PCL_LIBRARIES})
