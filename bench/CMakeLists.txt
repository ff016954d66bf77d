add_executable(roadmap-bench bench_main.cpp cases.cpp)
target_link_libraries(roadmap-bench PRIVATE roadmap_api httplib::httplib)
add_executable(relax-bench relax_bench.cpp cases.cpp)
target_link_libraries(relax-bench PRIVATE roadmap_api)
