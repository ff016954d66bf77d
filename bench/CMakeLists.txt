add_executable(roadmap-bench bench_main.cpp cases.cpp shapes.cpp refine_figures.cpp)
target_link_libraries(roadmap-bench PRIVATE roadmap_api httplib::httplib)

# The OMPL peer (issue 9): a benchmark comparison only, never a dependency of the server.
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
add_executable(roadmap-trajectory-bench trajectory_bench.cpp cases.cpp)
target_link_libraries(roadmap-trajectory-bench PRIVATE roadmap_plan)
add_executable(relax-bench relax_bench.cpp cases.cpp)
target_link_libraries(relax-bench PRIVATE roadmap_api)
add_executable(refine-lab EXCLUDE_FROM_ALL refine_lab.cpp cases.cpp shapes.cpp refine_figures.cpp)
target_link_libraries(refine-lab PRIVATE roadmap_api)
# The JSON share of a query (issue 10): Google Benchmark over real answers of a full roadmap.
find_package(benchmark REQUIRED)
add_executable(roadmap-json-bench json_bench.cpp cases.cpp)
target_link_libraries(roadmap-json-bench PRIVATE roadmap_api benchmark::benchmark)
# Throughput of the AVX-512 operations of the all-pairs kernel, for the roofline (docs/speed.md).
add_executable(roadmap-peak-probe EXCLUDE_FROM_ALL peak_probe.cpp)
target_compile_options(roadmap-peak-probe PRIVATE -mavx512f -mavx512dq)
