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
roadmap_test(motion_check_test)

# Integration tests: the real server on loopback, driven from Debian's python3 (with python3-jsonschema).
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEBIAN_PYTHON3)
  find_program(DEBIAN_PYTHON3 python3 REQUIRED)
endif()
set(ROADMAP_INTEGRATION_ENV
  ROADMAP_BIN=${PROJECT_BINARY_DIR}
  ROADMAP_SCRATCH=${ROADMAP_TEST_SCRATCH}
  ROADMAP_SCHEMAS=${PROJECT_SOURCE_DIR}/schema/http
  PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/integration
  PYTHONDONTWRITEBYTECODE=1)
foreach(suite test_server test_nginx test_cli)
  add_test(NAME integration.${suite}
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v ${suite}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(integration.${suite} PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600)
endforeach()
roadmap_test(refine_test)
