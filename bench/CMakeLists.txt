# Benchmarks print their figures and ratios measured in the same run; they are
# not tests (speed is never asserted by ctest).
add_executable(derive_bench derive_bench.cpp)
target_link_libraries(derive_bench PRIVATE sg_driver)

add_executable(extract_bench extract_bench.cpp)
target_link_libraries(extract_bench PRIVATE sg_driver sg_extractor)
target_compile_definitions(extract_bench PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(compare_bench compare_bench.cpp)
target_link_libraries(compare_bench PRIVATE sg_compare sg_runtime)

add_executable(guide_bench guide_bench.cpp)
target_link_libraries(guide_bench PRIVATE sg_extractor sg_runtime)
target_compile_definitions(guide_bench PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(guide_experiments guide_experiments.cpp)
target_link_libraries(guide_experiments PRIVATE sg_extractor sg_runtime)
target_compile_definitions(guide_experiments PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(grammar_recovery grammar_recovery.cpp)
target_link_libraries(grammar_recovery PRIVATE sg_driver sg_extractor sg_runtime)
target_compile_definitions(grammar_recovery PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(city_bench city_bench.cpp)
target_link_libraries(city_bench PRIVATE sg_extractor sg_runtime)
target_compile_definitions(city_bench PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(cloud_bench cloud_bench.cpp)
target_link_libraries(cloud_bench PRIVATE sg_driver sg_cloud sg_extractor sg_runtime)
target_compile_definitions(cloud_bench PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(output_bench output_bench.cpp)
target_link_libraries(output_bench PRIVATE sg_driver)

add_executable(jit_bench jit_bench.cpp)
target_link_libraries(jit_bench PRIVATE sg_runtime)
