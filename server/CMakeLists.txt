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

# The OpenAPI document (docs/http.md), built from schema/http/ and served at GET /v1/openapi.json.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB ROADMAP_HTTP_SCHEMAS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/http/*.json)
add_custom_command(
  OUTPUT ${PROJECT_BINARY_DIR}/openapi.json ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/openapi.py --schemas ${PROJECT_SOURCE_DIR}/schema/http
          --out ${PROJECT_BINARY_DIR}/openapi.json --cpp ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
  DEPENDS ${PROJECT_SOURCE_DIR}/scripts/openapi.py ${ROADMAP_HTTP_SCHEMAS}
  COMMENT "OpenAPI document from schema/http/")
target_sources(roadmap_server PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp)
