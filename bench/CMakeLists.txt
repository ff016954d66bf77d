add_executable(roadmap-bench bench_main.cpp cases.cpp shapes.cpp)
target_link_libraries(roadmap-bench PRIVATE roadmap_api httplib::httplib)
