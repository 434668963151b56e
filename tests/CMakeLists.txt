find_package(GTest REQUIRED)
include(GoogleTest)

# docs/cga-coverage.md is generated from the checker's tables: stale is a failure.
add_executable(sg_cga_coverage cga_coverage_tool.cpp)
target_link_libraries(sg_cga_coverage PRIVATE sg_compiler)
add_test(NAME docs/cga-coverage.md COMMAND sg_cga_coverage --check ${PROJECT_SOURCE_DIR}/docs/cga-coverage.md)
set_tests_properties(docs/cga-coverage.md PROPERTIES LABELS golden)

# Rule files as CityEngine users write them (tests/cga-corpus/README.md): all must check and derive.
add_test(NAME cga-corpus COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/cga-corpus.sh --splitgram $<TARGET_FILE:splitgram>
         --min-pass 100 ${CMAKE_CURRENT_SOURCE_DIR}/cga-corpus)
set_tests_properties(cga-corpus PROPERTIES LABELS golden)

# Golden .sg tests: one ctest test per file, expectations inline (see golden_runner.cpp).
add_executable(sg_golden golden_runner.cpp)
target_link_libraries(sg_golden PRIVATE sg_driver)

file(GLOB_RECURSE SG_GOLDEN_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.sg
  ${PROJECT_SOURCE_DIR}/examples/*.sg)
foreach(f ${SG_GOLDEN_FILES})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${f})
  add_test(NAME ${rel} COMMAND sg_golden ${f})
  set_tests_properties(${rel} PROPERTIES LABELS golden)
endforeach()

file(GLOB SG_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(sg_unit_tests ${SG_UNIT_SOURCES})
target_link_libraries(sg_unit_tests PRIVATE sg_driver sg_render GTest::gtest GTest::gtest_main assimp::assimp)
target_compile_definitions(sg_unit_tests PRIVATE
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SG_BINARY="$<TARGET_FILE:splitgram>")
add_dependencies(sg_unit_tests splitgram)
gtest_discover_tests(sg_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# A test manifest (JSON with a `cases` array): its text into JSON_VAR and the
# index of its last case into LAST_VAR; CMake reconfigures when it changes.
function(sg_read_manifest path json_var last_var)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} text)
  string(JSON count LENGTH "${text}" cases)
  math(EXPR last "${count} - 1")
  set(${json_var} "${text}" PARENT_SCOPE)
  set(${last_var} ${last} PARENT_SCOPE)
endfunction()

# Bad-input corpora: one ctest test per case of tests/bad/manifest.json.
add_executable(sg_bad_inputs bad_inputs_runner.cpp)
target_link_libraries(sg_bad_inputs PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
set(SG_BAD_MANIFEST ${CMAKE_CURRENT_SOURCE_DIR}/bad/manifest.json)
sg_read_manifest(${SG_BAD_MANIFEST} SG_BAD_JSON SG_BAD_LAST)
foreach(i RANGE ${SG_BAD_LAST})
  string(JSON case_name GET "${SG_BAD_JSON}" cases ${i} name)
  add_test(NAME bad/${case_name} COMMAND sg_bad_inputs $<TARGET_FILE:splitgram> ${SG_BAD_MANIFEST} ${case_name})
  set_tests_properties(bad/${case_name} PROPERTIES LABELS bad)
endforeach()

add_subdirectory(fuzz)

# Every grammar in the repo (examples, stdlib, golden tests) is formatted (those with deliberate syntax errors,
# tests/golden/parse/fail_*, cannot be).
file(GLOB_RECURSE SG_FORMATTED_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.sg ${PROJECT_SOURCE_DIR}/stdlib/*.sg
  ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.sg)
list(FILTER SG_FORMATTED_FILES EXCLUDE REGEX "/golden/parse/fail_[^/]*\\.sg$")
add_test(NAME fmt/check_repo COMMAND splitgram fmt --check ${SG_FORMATTED_FILES})
set_tests_properties(fmt/check_repo PROPERTIES LABELS golden)

# The extractor on real buildings of ../shared/data (skipped with a message
# when the folder is missing, failing then when CI=true).
file(GLOB SG_REALDATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/realdata/*.cpp)
add_executable(sg_realdata_tests ${SG_REALDATA_SOURCES})
target_link_libraries(sg_realdata_tests PRIVATE sg_extractor sg_cloud GTest::gtest GTest::gtest_main)
target_compile_definitions(sg_realdata_tests PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sg_realdata_tests PROPERTIES LABELS realdata DISCOVERY_TIMEOUT 60)

# The library gate over ../shared/data/meshes against the checked-in baseline.
add_test(NAME roundtrip/library_gate
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip_gate.sh $<TARGET_FILE:splitgram> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/library_gate)
set_tests_properties(roundtrip/library_gate PROPERTIES LABELS realdata)

# A CityJSON city's round trip: its library derived on its lots, compared as a
# whole and building by building.
add_test(NAME roundtrip/city/rotterdam
         COMMAND $<TARGET_FILE:splitgram> roundtrip ${PROJECT_SOURCE_DIR}/../shared/data/cities/rotterdam_subset.city.json
                 --max-chamfer 0.2% --max-hausdorff 1%)
set_tests_properties(roundtrip/city/rotterdam PROPERTIES LABELS realdata)

# Round trips (tests/roundtrip/manifest.json): examples as golden tests, the
# models of ../shared/data as realdata tests.
add_executable(sg_roundtrip roundtrip_runner.cpp)
target_link_libraries(sg_roundtrip PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
set(SG_ROUNDTRIP_MANIFEST ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip/manifest.json)
sg_read_manifest(${SG_ROUNDTRIP_MANIFEST} SG_RT_JSON SG_RT_LAST)
foreach(i RANGE ${SG_RT_LAST})
  string(JSON rt_name GET "${SG_RT_JSON}" cases ${i} name)
  string(JSON rt_model ERROR_VARIABLE rt_no_model GET "${SG_RT_JSON}" cases ${i} model)
  add_test(NAME roundtrip/${rt_name}
           COMMAND sg_roundtrip $<TARGET_FILE:splitgram> ${PROJECT_SOURCE_DIR} ${SG_ROUNDTRIP_MANIFEST} ${rt_name})
  if(rt_no_model)
    set_tests_properties(roundtrip/${rt_name} PROPERTIES LABELS golden)
  else()
    set_tests_properties(roundtrip/${rt_name} PROPERTIES LABELS realdata)
  endif()
endforeach()
