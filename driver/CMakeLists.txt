add_library(sg_driver STATIC lots.cpp commands.cpp points_cmd.cpp edit.cpp roundtrip.cpp roundtrip_library.cpp suggest.cpp lsp/symbols.cpp lsp/server.cpp)
# TOML manifests for the library gate: Debian's toml++ (compiled library).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
target_link_libraries(sg_driver PUBLIC sg_runtime sg_render sg_extractor sg_cloud sg_compare CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::TOMLPP)

add_executable(splitgram main.cpp)
# The command sits at the top of the build folder: build/splitgram.
set_target_properties(splitgram PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(splitgram PRIVATE sg_driver)
target_compile_definitions(sg_driver PRIVATE SPLITGRAM_VERSION="${PROJECT_VERSION}")
