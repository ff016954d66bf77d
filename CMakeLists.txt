cmake_minimum_required(VERSION 3.18)
project(continuum_roadmap VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for scripts/tidy.sh
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# -ffp-contract=off: the builder and every query compute tips with the same
# operations in the same order; fused multiply-adds in some call sites and not
# in others would move tips that lie on a cube face into the neighbouring cube.
# -fno-math-errno: sqrt may then be a vector instruction; nothing here reads errno after math.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-math-errno)

# Coverage-guided fuzzing (tests/fuzz/, scripts/fuzz.sh): every library is instrumented for libFuzzer and
# built under AddressSanitizer and UndefinedBehaviorSanitizer; clang only.
option(ROADMAP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(ROADMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROADMAP_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)  # Debian libcli11-dev, header-only

# Debian's cpp-httplib ships a compiled library and a pkg-config file but no CMake config.
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(HTTPLIB_LIBRARY NAMES cpp-httplib REQUIRED)
add_library(httplib::httplib UNKNOWN IMPORTED)
set_target_properties(httplib::httplib PROPERTIES
  IMPORTED_LOCATION "${HTTPLIB_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${HTTPLIB_INCLUDE_DIR}"
  # must match the definitions the library was compiled with (see cpp-httplib.pc)
  INTERFACE_COMPILE_DEFINITIONS "CPPHTTPLIB_OPENSSL_SUPPORT;CPPHTTPLIB_ZLIB_SUPPORT;CPPHTTPLIB_BROTLI_SUPPORT")

# Warnings are errors in the product's own code (src, builder, server, bench), not in tests/; a newer compiler
# with new warnings can build with -DROADMAP_WERROR=OFF.
option(ROADMAP_WERROR "Treat warnings as errors in the product's own targets" ON)
get_directory_property(roadmap_compile_options COMPILE_OPTIONS)
if(ROADMAP_WERROR)
  add_compile_options(-Werror)
endif()
add_subdirectory(src)
add_subdirectory(builder)
add_subdirectory(server)
add_subdirectory(bench)
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${roadmap_compile_options}")

if(ROADMAP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
