add_executable(roadmap-query query_main.cpp)
target_link_libraries(roadmap-query PRIVATE roadmap)

add_executable(roadmap-server main.cpp query_server.cpp metrics.cpp static_files.cpp)
target_link_libraries(roadmap-server PRIVATE roadmap httplib::httplib)
target_compile_definitions(roadmap-server PRIVATE ROADMAP_SOURCE_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
