add_executable(roadmap-query query_main.cpp)
target_link_libraries(roadmap-query PRIVATE roadmap)

add_executable(roadmap-server main.cpp query_server.cpp metrics.cpp admission.cpp batch.cpp)
target_link_libraries(roadmap-server PRIVATE roadmap httplib::httplib)
