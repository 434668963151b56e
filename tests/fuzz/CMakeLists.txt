# Fuzz targets. With SPLITGRAM_FUZZ (clang) they are libFuzzer binaries; in
# other builds they get a standalone main, so that saved crash inputs
# (regressions/<target>/) and the seed corpora replay as ctest tests.
set(SG_FUZZ_SEEDS_fuzz_grammar ${PROJECT_SOURCE_DIR}/tests/golden ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/tests/bad/grammars)
set(SG_FUZZ_SEEDS_fuzz_derive ${PROJECT_SOURCE_DIR}/tests/golden ${PROJECT_SOURCE_DIR}/examples)
set(SG_FUZZ_SEEDS_fuzz_mesh ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_mesh)
set(SG_FUZZ_SEEDS_fuzz_extract ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_extract)
foreach(target fuzz_grammar fuzz_derive fuzz_mesh fuzz_extract)
  if(SPLITGRAM_FUZZ)
    add_executable(${target} ${target}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    set(replay_flags -runs=0)
  else()
    add_executable(${target} ${target}.cpp standalone_main.cpp)
    set(replay_flags "")
  endif()
  target_link_libraries(${target} PRIVATE sg_runtime sg_extractor)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  add_test(NAME fuzz/${target}_replay
           COMMAND ${target} ${replay_flags} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target} ${SG_FUZZ_SEEDS_${target}})
  set_tests_properties(fuzz/${target}_replay PROPERTIES LABELS unit)
endforeach()
