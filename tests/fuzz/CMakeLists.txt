# Fuzz targets (tests/fuzz/README.md). Each target is one reader of chiaro's inputs.
#  - CHIARO_FUZZ=ON (clang): fuzz_<name>, libFuzzer executables (`make fuzz`).
#  - the normal test build: fuzz_replay_<name>, the same target with a plain main() that
#    replays the seed corpus and the minimised regressions as ctest tests.
set(CHIARO_FUZZ_TARGETS image mesh config scene pattern strokes cbrt frames colours)
set(CHIARO_FUZZ_LIBS chiaro_composite chiaro_render chiaro_material chiaro_motion chiaro_soften chiaro_pattern
  chiaro_core)

foreach(name IN LISTS CHIARO_FUZZ_TARGETS)
  if(CHIARO_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${CHIARO_FUZZ_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(CHIARO_BUILD_TESTS)
    add_executable(fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE ${CHIARO_FUZZ_LIBS})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay.${name} COMMAND fuzz_replay_${name} ${inputs})
    set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 120 LABELS fuzz
      # Full stacks for LeakSanitizer: libstdc++ has no frame pointers, and the fast
      # unwinder stops there before the third-party frames the suppressions name.
      ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR};ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0")
  endif()
endforeach()

# The mesh seed corpus's generator (tests/fuzz/make_corpus.sh); not a test.
if(CHIARO_BUILD_TESTS)
  add_executable(fuzz_export_meshes export_meshes.cpp)
  target_link_libraries(fuzz_export_meshes PRIVATE assimp::assimp)
endif()
