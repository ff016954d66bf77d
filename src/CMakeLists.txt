# One library per layer, each with only its own public include directory:
#   util <- model <- store <- plan <- api <- (server, builder, bench, query)
# A layer sees the public headers of the layers below it (linked PUBLIC) and its
# own private headers (its source directory); a backwards include does not compile
# (tests/layering/ proves it). docs/architecture.md says what each layer holds.
function(roadmap_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(roadmap_${name} STATIC ${L_SOURCES})
  target_include_directories(roadmap_${name}
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  target_link_libraries(roadmap_${name} PUBLIC ${L_PUBLIC_DEPS} PRIVATE ${L_PRIVATE_DEPS})
endfunction()

roadmap_layer(util
  SOURCES util/clock.cpp util/command_line.cpp util/progress_bar.cpp util/thread_pool.cpp util/text.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS CLI11::CLI11)
roadmap_layer(model
  SOURCES model/robot.cpp model/robot_json.cpp model/kinematics.cpp model/discretization.cpp
  PUBLIC_DEPS roadmap_util Eigen3::Eigen nlohmann_json::nlohmann_json)
roadmap_layer(store
  SOURCES store/hash.cpp store/fingerprint.cpp store/catalog.cpp store/shard_file.cpp store/builder.cpp store/reader.cpp
          store/maintenance.cpp
  PUBLIC_DEPS roadmap_model
  PRIVATE_DEPS SQLite::SQLite3)
roadmap_layer(plan
  SOURCES plan/obstacles.cpp plan/obstacle_box.cpp plan/obstacle_capsule.cpp plan/obstacle_points.cpp plan/cube_path.cpp plan/layered_relaxation.cpp plan/relaxation_kernels.cpp
          plan/tiled_relaxation.cpp plan/source_blocks.cpp plan/tile_kernels_avx512.cpp plan/tile_kernels_avx2.cpp plan/tile_kernels_baseline.cpp
          plan/planner.cpp plan/collision_purge.cpp plan/ik_baseline.cpp plan/metric.cpp plan/outcome.cpp plan/path.cpp
          plan/motion_check.cpp plan/clear_layered_search.cpp
          plan/trajectory.cpp plan/trajectory_path.cpp plan/trajectory_timing.cpp plan/trajectory_check.cpp
          plan/refine.cpp plan/refine_motion.cpp plan/refined_plan.cpp plan/refine_kinematics.cpp
          plan/refine_problem.cpp plan/refine_solvers.cpp
  PUBLIC_DEPS roadmap_store
  PRIVATE_DEPS NLopt::nlopt)
roadmap_layer(api
  SOURCES api/error.cpp api/request.cpp api/obstacle_json.cpp api/answer.cpp api/engine.cpp api/trajectory_json.cpp api/request_body.cpp
  PUBLIC_DEPS roadmap_plan)

# The catalog DDL lives in schema/catalog.sql and is compiled in from there.
file(READ ${PROJECT_SOURCE_DIR}/schema/catalog.sql ROADMAP_CATALOG_SQL)
configure_file(store/catalog_sql.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/store/catalog_sql.h @ONLY)
target_include_directories(roadmap_store PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/store)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/catalog.sql)

# One translation unit per instruction set; tile::kernelsForThisCpu() picks one at run time.
set_source_files_properties(plan/tile_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl")
set_source_files_properties(plan/tile_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
