add_executable(roadmap-query query_main.cpp routes.cpp)
target_link_libraries(roadmap-query PRIVATE roadmap_api)

add_executable(roadmap-server main.cpp query_server.cpp metrics.cpp routes.cpp http_status.cpp)
target_link_libraries(roadmap-server PRIVATE roadmap_api httplib::httplib)
