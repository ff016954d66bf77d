add_executable(roadmap-bench bench_main.cpp cases.cpp refine_figures.cpp)
target_link_libraries(roadmap-bench PRIVATE roadmap httplib::httplib)
add_executable(refine-lab EXCLUDE_FROM_ALL refine_lab.cpp cases.cpp refine_figures.cpp)
target_link_libraries(refine-lab PRIVATE roadmap)
