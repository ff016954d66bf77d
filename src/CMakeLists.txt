# One library per layer, each with only its own public include directory:
#   util <- model <- store <- plan (rooms below) <- api <- server <- (roadmap-server, roadmap-query)
#   sensors <- api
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
# Sensor decoders (depth images, PCD files): bytes in, points out; no HTTP or JSON. The api layer reads
# their metadata from requests.
roadmap_layer(sensors
  SOURCES sensors/depth_image.cpp sensors/pcd.cpp sensors/lzf.cpp sensors/sensor_pose.cpp
  PUBLIC_DEPS Eigen3::Eigen)
roadmap_layer(model
  SOURCES model/robot.cpp model/robot_json.cpp model/kinematics.cpp model/discretization.cpp
  PUBLIC_DEPS roadmap_util Eigen3::Eigen nlohmann_json::nlohmann_json)
roadmap_layer(store
  SOURCES store/hash.cpp store/fingerprint.cpp store/catalog.cpp store/shard_file.cpp store/builder.cpp store/reader.cpp
          store/maintenance.cpp store/batch.cpp
  PUBLIC_DEPS roadmap_model
  PRIVATE_DEPS SQLite::SQLite3)
# The planner, in rooms of its own (docs/architecture.md), each a library over the ones before it:
#   core <- collision <- motion <- relax <- search <- (sampling, ik, refine, trajectory) <- pipeline
# relax sees no roadmap (features in, costs out); search is the roadmap query.
function(plan_room name)
  cmake_parse_arguments(R "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(roadmap_plan_${name} STATIC ${R_SOURCES})
  target_include_directories(roadmap_plan_${name}
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/plan/${name}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/plan/${name})
  target_link_libraries(roadmap_plan_${name} PUBLIC ${R_PUBLIC_DEPS} PRIVATE ${R_PRIVATE_DEPS})
endfunction()

plan_room(core
  SOURCES plan/core/metric.cpp plan/core/outcome.cpp plan/core/path.cpp plan/core/tip_direction.cpp
  PUBLIC_DEPS roadmap_model)
plan_room(collision
  SOURCES plan/collision/obstacles.cpp plan/collision/obstacle_box.cpp plan/collision/obstacle_capsule.cpp
          plan/collision/obstacle_points.cpp plan/collision/distance_field.cpp
          plan/collision/cloud_downsample.cpp
  PUBLIC_DEPS roadmap_plan_core)
plan_room(motion
  SOURCES plan/motion/motion_check.cpp plan/motion/validity.cpp
  PUBLIC_DEPS roadmap_plan_collision)
plan_room(relax
  SOURCES plan/relax/tiled_relaxation.cpp plan/relax/all_pairs_relaxation.cpp plan/relax/relaxation_kernels.cpp
          plan/relax/source_blocks.cpp plan/relax/tile_kernels_avx512.cpp plan/relax/tile_kernels_avx2.cpp
          plan/relax/tile_kernels_baseline.cpp
  PUBLIC_DEPS roadmap_plan_core)
plan_room(search
  SOURCES plan/search/planner.cpp plan/search/cube_path.cpp plan/search/collision_purge.cpp
          plan/search/clear_layered_search.cpp
  PUBLIC_DEPS roadmap_plan_relax roadmap_plan_motion roadmap_store)
plan_room(ik
  SOURCES plan/ik/ik_baseline.cpp
  PUBLIC_DEPS roadmap_plan_motion)
plan_room(refine
  SOURCES plan/refine/refine.cpp plan/refine/refine_kinematics.cpp plan/refine/refine_problem.cpp
          plan/refine/path_solver.cpp
  PUBLIC_DEPS roadmap_plan_motion)
plan_room(trajectory
  SOURCES plan/trajectory/trajectory.cpp plan/trajectory/trajectory_path.cpp plan/trajectory/trajectory_timing.cpp
          plan/trajectory/trajectory_check.cpp
  PUBLIC_DEPS roadmap_plan_motion)
plan_room(sampling
  SOURCES plan/sampling/rrt_connect.cpp
  PUBLIC_DEPS roadmap_plan_search)
plan_room(pipeline
  SOURCES plan/pipeline/refined_plan.cpp plan/pipeline/portfolio_plan.cpp plan/pipeline/answer_trajectory.cpp
          plan/pipeline/plan_answer.cpp
  PUBLIC_DEPS roadmap_plan_search roadmap_plan_sampling roadmap_plan_ik roadmap_plan_refine roadmap_plan_trajectory)
roadmap_layer(api
  SOURCES api/error.cpp api/request.cpp api/obstacle_json.cpp api/answer.cpp api/engine.cpp api/trajectory_json.cpp api/request_body.cpp
          api/endpoints/plan.cpp api/endpoints/ik.cpp api/endpoints/fk.cpp api/endpoints/roadmap.cpp api/endpoints/batch.cpp api/endpoints/reach.cpp api/endpoints/scenes.cpp api/scene_store.cpp
          api/sensor_json.cpp api/base64.cpp
  PUBLIC_DEPS roadmap_plan_pipeline roadmap_sensors)

# The catalog DDL lives in schema/catalog.sql and is compiled in from there.
file(READ ${PROJECT_SOURCE_DIR}/schema/catalog.sql ROADMAP_CATALOG_SQL)
configure_file(store/catalog_sql.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/store/catalog_sql.h @ONLY)
target_include_directories(roadmap_store PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/store)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/catalog.sql)

# One translation unit per instruction set; tile::kernelsFor<M>() picks one at run time. They see
# metric.h and so Eigen, which wants -mfma beside -mavx512f (every AVX-512 CPU has FMA, and
# -ffp-contract=off keeps the compiler from fusing on its own).
set_source_files_properties(plan/relax/tile_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mfma")
set_source_files_properties(plan/relax/tile_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
