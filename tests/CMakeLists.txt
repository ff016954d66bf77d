find_package(GTest REQUIRED)

set(ROADMAP_TEST_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${ROADMAP_TEST_SCRATCH})

function(roadmap_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE roadmap_api GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROADMAP_TEST_SCRATCH="${ROADMAP_TEST_SCRATCH}"
    ROADMAP_BUILD_EXE="$<TARGET_FILE:roadmap-build>")
  add_dependencies(${name} roadmap-build)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

include(GoogleTest)
roadmap_test(kinematics_test)
roadmap_test(store_test)
# The store tests read and damage shard files, so they see the store's private headers.
target_include_directories(store_test PRIVATE ${PROJECT_SOURCE_DIR}/src/store)
roadmap_test(planner_test)
roadmap_test(obstacles_test)
roadmap_test(motion_check_test)
roadmap_test(motion_check_shapes_test)
roadmap_test(collision_purge_test)
target_include_directories(collision_purge_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/search)
roadmap_test(trajectory_test)
target_link_libraries(trajectory_test PRIVATE glpk)  # the exact LP reference
roadmap_test(trajectory_api_test)
roadmap_test(tiled_relaxation_test)
roadmap_test(source_blocks_test)
# The best-source search is private to the plan layer.
target_include_directories(source_blocks_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
roadmap_test(refine_test)
# A metric defined only in the test, with its own kernels per instruction set.
roadmap_test(metric_extension_test metric_extension_kernels_avx512.cpp metric_extension_kernels_avx2.cpp
             metric_extension_kernels_baseline.cpp)
target_include_directories(metric_extension_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
set_source_files_properties(metric_extension_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mfma")
set_source_files_properties(metric_extension_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
roadmap_test(request_test)
roadmap_test(util_test)
roadmap_test(server_unit_test ${PROJECT_SOURCE_DIR}/server/metrics.cpp ${PROJECT_SOURCE_DIR}/server/routes.cpp
             ${PROJECT_SOURCE_DIR}/server/http_status.cpp)
target_include_directories(server_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_include_directories(util_test PRIVATE ${PROJECT_SOURCE_DIR}/src/store)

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
foreach(suite test_server test_hostile test_cli test_obstacles test_trajectory test_client test_static)
  add_test(NAME integration.${suite}
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v ${suite}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(integration.${suite} PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600)
endforeach()

# Layering: a source of one layer that includes a header of a layer above must not compile.
# Each probe is compiled with exactly the include path of its layer; the control probes (a header
# of the same layer) must compile, so that a failure means the include path and nothing else.
function(layering_probe name layer header expect_failure)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL layering/backwards_include.cpp)
  target_link_libraries(${name} PRIVATE roadmap_${layer})
  target_compile_definitions(${name} PRIVATE "LAYERING_HEADER=<${header}>")
  add_test(NAME layering.${name} COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${name})
  set_tests_properties(layering.${name} PROPERTIES RESOURCE_LOCK build_tree)
  if(expect_failure)
    set_tests_properties(layering.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${header}: No such file")
  endif()
endfunction()
layering_probe(model_includes_engine model roadmap/engine.h TRUE)
layering_probe(model_includes_catalog model roadmap/catalog.h TRUE)
layering_probe(store_includes_planner store roadmap/planner.h TRUE)
layering_probe(plan_includes_engine plan roadmap/engine.h TRUE)
layering_probe(plan_includes_store_format plan format.h TRUE)
layering_probe(model_includes_kinematics model roadmap/kinematics.h FALSE)
layering_probe(api_includes_planner api roadmap/planner.h FALSE)

# The viewer in Debian's chromium (headless, WebGL through SwiftShader), driven by playwright-core from npm.
add_test(NAME browser.viewer
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_viewer_test.py)
set_tests_properties(browser.viewer PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600)
