add_library(roadmap
  model/robot.cpp
  model/kinematics.cpp
  model/discretization.cpp
  model/cli.cpp
  store/hash.cpp
  store/catalog.cpp
  store/shard_file.cpp
  store/builder.cpp
  store/reader.cpp
  plan/obstacles.cpp
  plan/cube_path.cpp
  plan/thread_pool.cpp
  plan/layered_relaxation.cpp
  plan/relaxation_kernels.cpp
  plan/planner.cpp
  plan/ik_baseline.cpp
  plan/refine.cpp
  plan/refine_motion.cpp
  plan/refined_plan.cpp
  plan/refine_kinematics.cpp
  plan/refine_problem.cpp
  plan/refine_solvers.cpp
  plan/motion_check.cpp
  plan/clear_layered_search.cpp
  api/engine.cpp
)
target_include_directories(roadmap PUBLIC include PRIVATE .)
target_link_libraries(roadmap PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
                              PRIVATE SQLite::SQLite3 NLopt::nlopt)

# The catalog DDL lives in schema/catalog.sql and is compiled in from there.
file(READ ${PROJECT_SOURCE_DIR}/schema/catalog.sql ROADMAP_CATALOG_SQL)
configure_file(store/catalog_sql.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/store/catalog_sql.h @ONLY)
target_include_directories(roadmap PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/catalog.sql)
