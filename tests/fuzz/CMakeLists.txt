# One libFuzzer target per source file here: NAME.cpp becomes the executable fuzz_NAME, its seeds are
# corpus/NAME/ and scripts/fuzz.sh reads its input size limit from the file's "// max_len: N" line.
# Adding a target is adding its file.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(fuzz_targets)
foreach(source ${fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE roadmap_api SQLite::SQLite3)
  # The store's private headers: the shard layout and the file hash.
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support
                                                  ${PROJECT_SOURCE_DIR}/src/store)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND fuzz_targets fuzz_${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${fuzz_targets})
