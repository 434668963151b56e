cmake_minimum_required(VERSION 3.20)
# C is needed: PCL (through VTK/MPI) and Debian's LLVM config probe the C compiler.
project(splitgram VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPLITGRAM_WITH_TESTS "Build the test suite" ON)
option(SPLITGRAM_WITH_BENCH "Build the benchmarks" ON)
# Sanitizers for the whole build: "address,undefined" or "thread" (see CMakePresets.json).
set(SPLITGRAM_SANITIZE "" CACHE STRING "Sanitizers to build with: empty, address,undefined, or thread")
# libFuzzer targets under tests/fuzz (clang only).
option(SPLITGRAM_FUZZ "Build the fuzz targets as libFuzzer binaries" OFF)
# The optional JIT (runtime/jit/, `derive --engine jit`): ON builds it when
# LLVM 14 is found and goes on without it (a status line says so) when not.
option(SPLITGRAM_WITH_LLVM "Build the LLVM JIT for grammar expressions" ON)

# LLVM's linker when it is there: it links the test and tool executables in
# well under a second each, where GNU ld takes 5-15 s (most of a warm rebuild).
option(SPLITGRAM_USE_LLD "Link with ld.lld when it is installed" ON)
if(SPLITGRAM_USE_LLD)
  find_program(SPLITGRAM_LLD ld.lld)
  if(SPLITGRAM_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(SPLITGRAM_SANITIZE)
  add_compile_options(-fsanitize=${SPLITGRAM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SPLITGRAM_SANITIZE})
endif()
if(SPLITGRAM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(antlr4-runtime REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
find_package(PkgConfig REQUIRED)
# PCL for point clouds; included only in runtime/points/points_pcd.cpp,
# point_index.cpp and extractor/points/cloud_segment.cpp, cloud_label.cpp.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features sample_consensus segmentation registration)
find_program(ANTLR4_TOOL antlr4 REQUIRED)
if(SPLITGRAM_WITH_LLVM)
  # Several LLVM versions may be installed; the JIT is written for 14's ORC.
  find_package(LLVM 14 CONFIG HINTS /usr/lib/llvm-14/lib/cmake/llvm)
  if(LLVM_FOUND)
    message(STATUS "JIT: LLVM ${LLVM_PACKAGE_VERSION} from ${LLVM_DIR}")
  else()
    message(STATUS "JIT: LLVM 14 not found, building without it (derive runs the interpreter)")
    set(SPLITGRAM_WITH_LLVM OFF)
  endif()
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(compiler)
add_subdirectory(runtime)
add_subdirectory(extractor)
add_subdirectory(driver)

if(SPLITGRAM_WITH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPLITGRAM_WITH_BENCH)
  add_subdirectory(bench)
endif()

# Under ThreadSanitizer every executable carries the suppressions for the
# third-party libraries we link but never call (cmake/tsan_suppressions.cpp).
if(SPLITGRAM_SANITIZE MATCHES "thread")
  add_library(sg_tsan_suppressions OBJECT cmake/tsan_suppressions.cpp)
  function(sg_link_tsan_suppressions dir)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target IN LISTS targets)
      get_target_property(type ${target} TYPE)
      if(type STREQUAL "EXECUTABLE")
        target_link_libraries(${target} PRIVATE sg_tsan_suppressions)
      endif()
    endforeach()
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(subdir IN LISTS subdirs)
      sg_link_tsan_suppressions(${subdir})
    endforeach()
  endfunction()
  sg_link_tsan_suppressions(${PROJECT_SOURCE_DIR})
endif()
