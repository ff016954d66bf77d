add_executable(roadmap-build main.cpp)
target_link_libraries(roadmap-build PRIVATE roadmap_store)
