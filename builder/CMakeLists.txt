add_executable(roadmap-build main.cpp batch_report.cpp)
target_link_libraries(roadmap-build PRIVATE roadmap_store)
