cmake_minimum_required(VERSION 3.25)
project(rotordem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROTORDEM_WERROR "Treat warnings as errors on rotordem targets" ON)
option(ROTORDEM_BUILD_TESTS "Build the test suite" ON)
option(ROTORDEM_BUILD_SERVER "Build the HTTP server (Boost.Beast, SQLite)" ON)

# Never -ffast-math: it turns isnan into false and silences divergence checks (STYLE.md).
add_library(rotordem_warnings INTERFACE)
target_compile_options(rotordem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion
  -Wno-sign-conversion -fno-fast-math
  # GCC 12 reports std::string concatenation at -O3 as overlapping memcpy (a false positive,
  # GCC bug 105651).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(ROTORDEM_WERROR)
  target_compile_options(rotordem_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX HL)  # HL: H5DS dimension scales
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)

if(ROTORDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
