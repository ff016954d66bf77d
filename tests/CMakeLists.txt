find_package(GTest REQUIRED)

set(ROADMAP_TEST_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${ROADMAP_TEST_SCRATCH})

function(roadmap_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE roadmap GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROADMAP_TEST_SCRATCH="${ROADMAP_TEST_SCRATCH}"
    ROADMAP_BUILD_EXE="$<TARGET_FILE:roadmap-build>")
  add_dependencies(${name} roadmap-build)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

include(GoogleTest)
roadmap_test(kinematics_test)
roadmap_test(store_test)
roadmap_test(planner_test)
