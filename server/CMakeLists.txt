add_executable(roadmap-query query_main.cpp)
target_link_libraries(roadmap-query PRIVATE roadmap)
