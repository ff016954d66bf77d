find_package(GTest REQUIRED)

set(ROADMAP_TEST_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${ROADMAP_TEST_SCRATCH})

# roadmap_test(<room>/<name> [sources...]): tests/<room>/<name>.cpp as the gtest executable <name>, labelled unit.
function(roadmap_test path)
  get_filename_component(name ${path} NAME)
  get_filename_component(dir ${path} DIRECTORY)
  list(TRANSFORM ARGN PREPEND ${dir}/)
  add_executable(${name} ${path}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE roadmap_api GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    ROADMAP_TEST_SCRATCH="${ROADMAP_TEST_SCRATCH}"
    ROADMAP_BUILD_EXE="$<TARGET_FILE:roadmap-build>")
  add_dependencies(${name} roadmap-build)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
endfunction()

include(GoogleTest)
# room_test(<room>/<name> <libraries...>): like roadmap_test, linked against only the rooms it tests, so that it
# builds whatever the rooms above them are doing.
function(room_test path)
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE ROADMAP_TEST_SCRATCH="${ROADMAP_TEST_SCRATCH}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
endfunction()

# The sensor decoders are below the api layer: their test links them alone.
add_executable(sensors_test sensors/sensors_test.cpp)
target_link_libraries(sensors_test PRIVATE roadmap_sensors GTest::gtest GTest::gtest_main)
gtest_discover_tests(sensors_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
roadmap_test(util/util_test)
target_include_directories(util_test PRIVATE ${PROJECT_SOURCE_DIR}/src/store)
roadmap_test(model/kinematics_test)
room_test(model/sections_model_test roadmap_model)
roadmap_test(store/store_test)
# The store tests read and damage shard files, so they see the store's private headers.
target_include_directories(store_test PRIVATE ${PROJECT_SOURCE_DIR}/src/store)
roadmap_test(store/fleet_store_test)
# The migration tests read PRAGMA user_version themselves and copy a store written before named robots.
target_link_libraries(fleet_store_test PRIVATE SQLite::SQLite3)
target_compile_definitions(fleet_store_test PRIVATE ROADMAP_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
room_test(store/sections_store_test roadmap_store SQLite::SQLite3)
target_compile_definitions(sections_store_test PRIVATE ROADMAP_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
roadmap_test(store/fuzz_regression_test)
target_link_libraries(fuzz_regression_test PRIVATE SQLite::SQLite3)
roadmap_test(plan/collision/obstacles_test)
roadmap_test(plan/collision/arm_collision_test)
roadmap_test(plan/collision/distance_field_test)
roadmap_test(plan/collision/cloud_prepare_test)
roadmap_test(plan/motion/motion_check_test)
roadmap_test(plan/motion/motion_check_shapes_test)
room_test(plan/motion/sections_motion_check_test roadmap_plan_motion)
roadmap_test(plan/relax/tiled_relaxation_test)
roadmap_test(plan/relax/source_blocks_test)
# The best-source search is private to the plan layer.
target_include_directories(source_blocks_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
# Each instruction set's tile kernels against the baseline's: private to the relax room.
roadmap_test(plan/relax/tile_kernels_test)
target_include_directories(tile_kernels_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
# A metric defined only in the test, with its own kernels per instruction set.
roadmap_test(plan/relax/metric_extension_test metric_extension_kernels_avx512.cpp metric_extension_kernels_avx2.cpp
             metric_extension_kernels_baseline.cpp)
target_include_directories(metric_extension_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
set_source_files_properties(plan/relax/metric_extension_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mfma")
set_source_files_properties(plan/relax/metric_extension_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
roadmap_test(plan/search/planner_test)
roadmap_test(plan/search/cloud_field_plan_test)
roadmap_test(plan/search/collision_purge_test)
room_test(plan/search/sections_planner_test roadmap_plan_search)
room_test(plan/search/sections_collision_purge_test roadmap_plan_search)
target_include_directories(sections_collision_purge_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/search)
target_include_directories(collision_purge_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/search)
roadmap_test(plan/ik/ik_baseline_test)
roadmap_test(plan/refine/refine_test)
# The direction row's Jacobian is checked against differences of the private problem.
target_include_directories(refine_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/refine)
# The kinematics and the program over 1 to 5 sections are checked against differences and the spec's chain.
roadmap_test(plan/refine/refine_sections_test)
target_include_directories(refine_sections_test PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/refine)
roadmap_test(plan/trajectory/trajectory_test)
target_link_libraries(trajectory_test PRIVATE glpk)  # the exact LP reference
roadmap_test(plan/pipeline/portfolio_test)
roadmap_test(plan/sampling/rrt_connect_test)
roadmap_test(plan/pipeline/plan_answer_test)
roadmap_test(api/request_test)
roadmap_test(api/scene_store_test)
roadmap_test(api/trajectory_api_test)
roadmap_test(server/server_unit_test)
target_link_libraries(server_unit_test PRIVATE roadmap_server)
roadmap_test(server/access_test)
target_link_libraries(access_test PRIVATE roadmap_server)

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
foreach(suite test_server test_hostile test_limits_and_recovery test_bodies test_cli test_fleet_cli test_parity test_obstacles test_scenes
              test_trajectory test_client test_static test_fleet test_deadline test_access test_bounded_work
              test_sensor_scenes test_openapi test_client_install test_client_sections test_schema_sections test_fleet_sections)
  add_test(NAME integration.${suite}
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v ${suite}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(integration.${suite} PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600
                       LABELS integration)
endforeach()

# Layering: a source of one layer that includes a header of a layer above must not compile.
# Each probe is compiled with exactly the include path of its layer; the control probes (a header
# of the same layer) must compile, so that a failure means the include path and nothing else.
function(layering_probe name layer header expect_failure)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL layering/backwards_include.cpp)
  target_link_libraries(${name} PRIVATE roadmap_${layer})
  target_compile_definitions(${name} PRIVATE "LAYERING_HEADER=<${header}>")
  add_test(NAME layering.${name} COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${name})
  set_tests_properties(layering.${name} PROPERTIES RESOURCE_LOCK build_tree LABELS layering)
  if(expect_failure)
    set_tests_properties(layering.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${header}: No such file")
  endif()
endfunction()
layering_probe(model_includes_engine model roadmap/api/engine.h TRUE)
layering_probe(model_includes_catalog model roadmap/store/catalog.h TRUE)
layering_probe(store_includes_planner store roadmap/search/planner.h TRUE)
layering_probe(plan_includes_engine plan_pipeline roadmap/api/engine.h TRUE)
layering_probe(plan_includes_store_format plan_search format.h TRUE)
layering_probe(model_includes_kinematics model roadmap/model/kinematics.h FALSE)
layering_probe(sensors_includes_request sensors roadmap/api/request.h TRUE)
layering_probe(api_includes_pcd api roadmap/sensors/pcd.h FALSE)
layering_probe(api_includes_planner api roadmap/search/planner.h FALSE)
# The planner's rooms: core <- collision <- motion <- relax <- search <- (ik, refine, trajectory) <- pipeline.
layering_probe(core_includes_obstacles plan_core roadmap/collision/obstacles.h TRUE)
layering_probe(collision_includes_validity plan_collision roadmap/motion/validity.h TRUE)
layering_probe(relax_includes_motion_check plan_relax roadmap/motion/motion_check.h TRUE)
layering_probe(relax_includes_planner plan_relax roadmap/search/planner.h TRUE)
layering_probe(relax_includes_reader plan_relax roadmap/store/reader.h TRUE)
layering_probe(search_includes_refine plan_search roadmap/refine/refine.h TRUE)
layering_probe(refine_includes_planner plan_refine roadmap/search/planner.h TRUE)
layering_probe(refine_includes_ik plan_refine roadmap/ik/ik_baseline.h TRUE)
layering_probe(trajectory_includes_refine plan_trajectory roadmap/refine/refine.h TRUE)
layering_probe(ik_includes_refined_plan plan_ik roadmap/pipeline/refined_plan.h TRUE)
layering_probe(search_includes_private_kernels plan_search tile_kernels.h TRUE)
layering_probe(pipeline_includes_server_routes plan_pipeline roadmap/server/routes.h TRUE)
layering_probe(relax_includes_metric plan_relax roadmap/core/metric.h FALSE)
layering_probe(pipeline_includes_planner plan_pipeline roadmap/search/planner.h FALSE)
layering_probe(search_includes_validity plan_search roadmap/motion/validity.h FALSE)
# An include by relative path would step around every include directory above.
add_test(NAME layering.no_relative_includes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/no_relative_includes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering.no_relative_includes PROPERTIES LABELS layering)
layering_probe(api_includes_routes api roadmap/server/routes.h TRUE)
layering_probe(server_includes_routes server roadmap/server/routes.h FALSE)

# The viewer in Debian's chromium (headless, WebGL through SwiftShader), driven by playwright-core from npm.
add_test(NAME browser.viewer
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_viewer_test.py)
set_tests_properties(browser.viewer PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600 LABELS browser)
add_test(NAME browser.viewer_token
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_viewer_test.py --auth)
set_tests_properties(browser.viewer_token PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" TIMEOUT 600
                     LABELS browser)

# The viewer on arms of two and four sections: its files from web/, its API faked by the test (no server).
add_test(NAME browser.viewer_sections
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/browser/sections_test.mjs
                 --screenshot ${ROADMAP_TEST_SCRATCH}/viewer-sections.png)
set_tests_properties(browser.viewer_sections PROPERTIES TIMEOUT 300 LABELS browser)

# NLopt and Google Benchmark serve benchmarks only: the product configures without them.
add_test(NAME layering.optional_benchmark_dependencies
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/optional_dependencies.sh ${PROJECT_SOURCE_DIR}
                 ${ROADMAP_TEST_SCRATCH}/configure-without-optional)
set_tests_properties(layering.optional_benchmark_dependencies PROPERTIES LABELS layering)

# Deployment on an existing engine (docs/spec.md 12.5). The manifests against the server, as YAML; and the
# Swarm stack for real (the image, two replicas under load through a kill and a rollout), skipped with its
# reason where no docker engine can run.
add_test(NAME deploy.manifests COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_manifests
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/container)
set_tests_properties(deploy.manifests PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" LABELS container)
add_test(NAME container.stack COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/container/test_stack.py)
set_tests_properties(container.stack PROPERTIES ENVIRONMENT "${ROADMAP_INTEGRATION_ENV}" LABELS container
                     SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK docker_engine)

# Style: every C++ file as .clang-format writes it (clang-format 14, installed by scripts/install-deps.sh).
find_program(ROADMAP_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(ROADMAP_CLANG_FORMAT)
  add_test(NAME style.format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/style/format_check.sh)
  set_tests_properties(style.format PROPERTIES ENVIRONMENT "CLANG_FORMAT=${ROADMAP_CLANG_FORMAT}" LABELS style)
else()
  message(STATUS "clang-format not found: the style.format test is not registered")
endif()

# Docs: every code name docs/architecture.md mentions, and every path and flag of README.md and docs/, is in the tree.
add_test(NAME style.docs_names COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/style/docs_names_check.py)
add_test(NAME style.docs_names_catches_misses COMMAND ${DEBIAN_PYTHON3} -m unittest -v docs_names_check_test
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/style)
set_tests_properties(style.docs_names style.docs_names_catches_misses PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" LABELS style)
