# Everything of the server but its two mains: the HTTP adapter, the route table, the robots' registry,
# admission, metrics and the viewer's files. Its public headers are under include/roadmap/server/; nothing reaches them
# but through linking roadmap_server (tests/layering/ proves the api layer cannot).
add_library(roadmap_server STATIC query_server.cpp access.cpp metrics.cpp routes.cpp http_status.cpp admission.cpp static_files.cpp
  connection_watch.cpp robot_registry.cpp store_robots.cpp)
target_include_directories(roadmap_server
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadmap_server PUBLIC roadmap_api PRIVATE httplib::httplib)
target_compile_definitions(roadmap_server PRIVATE ROADMAP_SOURCE_WEB_DIR="${PROJECT_SOURCE_DIR}/web")

add_executable(roadmap-query query_main.cpp)
target_link_libraries(roadmap-query PRIVATE roadmap_server)

add_executable(roadmap-server main.cpp)
target_link_libraries(roadmap-server PRIVATE roadmap_server)
