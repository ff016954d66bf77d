# Benchmarks: tools over the product's libraries, never linked into it. What only a benchmark
# needs (OMPL, NLopt, Google Benchmark) is optional: the benchmark that needs it is built when found.
add_library(roadmap_bench_cases STATIC cases.cpp shapes.cpp camera_scene.cpp scene_file.cpp scene_bench.cpp)
target_link_libraries(roadmap_bench_cases PUBLIC roadmap_api)

# Comparison solvers for the refinement reach the refine room's private problem and solver headers.
add_library(roadmap_bench_refine STATIC refine_solvers.cpp refine_figures.cpp)
target_link_libraries(roadmap_bench_refine PUBLIC roadmap_bench_cases)
target_include_directories(roadmap_bench_refine PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/refine)
find_package(NLopt QUIET)  # Debian libnlopt-cxx-dev: SLSQP and MMA for --refine-solvers
if(NLopt_FOUND)
  target_link_libraries(roadmap_bench_refine PRIVATE NLopt::nlopt)
  target_compile_definitions(roadmap_bench_refine PRIVATE ROADMAP_WITH_NLOPT)
endif()

add_executable(roadmap-bench bench_main.cpp)
target_link_libraries(roadmap-bench PRIVATE roadmap_bench_refine httplib::httplib)

# The OMPL peer: a benchmark comparison only, never a dependency of the server.
option(ROADMAP_WITH_OMPL "Build the OMPL RRT-Connect peer into roadmap-bench (--peer ompl)" OFF)
if(ROADMAP_WITH_OMPL)
  find_package(ompl REQUIRED)
  target_sources(roadmap-bench PRIVATE ompl_peer.cpp)
  target_include_directories(roadmap-bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  # Only libompl itself: Debian's OMPL_LIBRARIES also names Boost's development symlinks, which libompl-dev
  # does not pull in; libompl.so brings its Boost runtime libraries along.
  list(GET OMPL_LIBRARIES 0 OMPL_CORE_LIBRARY)
  target_link_libraries(roadmap-bench PRIVATE ${OMPL_CORE_LIBRARY})
  target_compile_definitions(roadmap-bench PRIVATE ROADMAP_WITH_OMPL)
endif()
add_executable(roadmap-trajectory-bench trajectory_bench.cpp)
target_link_libraries(roadmap-trajectory-bench PRIVATE roadmap_bench_cases)
# The k-d tree relaxation the tiled kernels replaced, against them and the all-pairs reference.
add_executable(relax-bench relax_bench.cpp kd_relaxation.cpp)
target_link_libraries(relax-bench PRIVATE roadmap_bench_cases)
target_include_directories(relax-bench PRIVATE ${PROJECT_SOURCE_DIR}/src/plan/relax)
add_executable(refine-lab refine_lab.cpp)
target_link_libraries(refine-lab PRIVATE roadmap_bench_refine)
# The JSON share of a query: Google Benchmark over real answers of a full roadmap.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(roadmap-json-bench json_bench.cpp)
  target_link_libraries(roadmap-json-bench PRIVATE roadmap_bench_cases benchmark::benchmark)
  target_include_directories(roadmap-json-bench PRIVATE ${PROJECT_SOURCE_DIR}/src/api)
endif()
# Throughput of the AVX-512 operations of the all-pairs kernel, for the roofline (docs/speed.md).
add_executable(roadmap-peak-probe EXCLUDE_FROM_ALL peak_probe.cpp)
target_compile_options(roadmap-peak-probe PRIVATE -mavx512f -mavx512dq)
# The clearance query's cost per configuration for point clouds, with and without the distance field.
add_executable(roadmap-clearance-bench clearance_bench.cpp)
target_link_libraries(roadmap-clearance-bench PRIVATE roadmap_bench_cases)
# What a scene replaced from one depth frame costs before it can be planned against, step by step.
add_executable(roadmap-prepare-bench prepare_bench.cpp)
target_link_libraries(roadmap-prepare-bench PRIVATE roadmap_bench_cases)
