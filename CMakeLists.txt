cmake_minimum_required(VERSION 3.22)
project(safewalk VERSION 0.2.0 LANGUAGES CXX)

# ---- options (all prefixed) -------------------------------------------------
# Added by a parent project (add_subdirectory), safewalk builds its libraries
# and executables only: tests, benchmarks and install rules default to off.
option(SAFEWALK_BUILD_TESTS "Build the gtest suites (ctest)" ${PROJECT_IS_TOP_LEVEL})
option(SAFEWALK_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SAFEWALK_WITH_IPOPT "Use Ipopt as the independent reference solver in tests and benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(SAFEWALK_WITH_DDS "Build the DDS parts (idl, client, service, safewalk-sim)" ON)
option(SAFEWALK_INSTALL "Install rules and the exported CMake package" ${PROJECT_IS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Our own build tree (also under a parent project): <build>/bin, <build>/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
option(SAFEWALK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (.ci/run sets it)" OFF)
add_compile_options(-Wall -Wextra -Wshadow)
if(SAFEWALK_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()

# The shipped data (QoS, server.yaml, scenarios, maps): the source tree's
# config/ in the build tree, <prefix>/share/safewalk when installed. Both are
# known to safewalk::paths, which finds the one that applies at run time.
include(GNUInstallDirs)
set(SAFEWALK_SOURCE_CONFIG_DIR ${PROJECT_SOURCE_DIR}/config)
set(SAFEWALK_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/safewalk)
set(SAFEWALK_INSTALL_FULL_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/safewalk)
set(SAFEWALK_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/safewalk)

# safewalk::version — safewalk/version.hpp (safewalk::kVersion), for --version.
configure_file(server/cli/version.hpp.in ${PROJECT_BINARY_DIR}/generated/include/safewalk/version.hpp @ONLY)
add_library(safewalk_version INTERFACE)
add_library(safewalk::version ALIAS safewalk_version)
target_include_directories(safewalk_version INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)

# ---- dependencies (Debian 12 packages) --------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl REQUIRED)
find_package(Threads REQUIRED)
if(SAFEWALK_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
endif()
if(SAFEWALK_WITH_IPOPT)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
endif()
if(SAFEWALK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(SAFEWALK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# safewalk_add_test(<name> SOURCES <files...> LIBS <targets...> LABELS <label>...)
# One helper adds a gtest executable; ctest discovers its cases and gives every
# case the executable's labels (`ctest -L solver`, `ctest -LE slow`).
# The labels are set by a script that runs after discovery: gtest_discover_tests
# (CMake 3.25) writes its PROPERTIES unquoted, so a list-valued LABELS would be
# flattened into wrong property pairs.
# DDS tests claim a domain no other process holds (tests/support/
# private_domain.hpp, an flock on /tmp/safewalk-dds-domain-<id>.lock) and,
# besides, take one ctest lock: never two DDS tests at a time (they start
# servers and time out on discovery); the other tests still run beside them.
function(safewalk_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    SAFEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SAFEWALK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(_props)
  if("dds" IN_LIST ARG_LABELS)
    list(APPEND _props RESOURCE_LOCK safewalk_dds_domains)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_cases PROPERTIES ${_props})
  set(_labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${_labels_file}
    "if(${name}_cases)\n  set_tests_properties(\${${name}_cases} PROPERTIES LABELS \"${ARG_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_labels_file})
endfunction()

# ---- components: one folder = one target = one namespace --------------------
if(SAFEWALK_WITH_DDS)
  add_subdirectory(idl)
endif()
add_subdirectory(server)
if(SAFEWALK_WITH_DDS)
  add_subdirectory(client)
endif()
add_subdirectory(sim)
if(SAFEWALK_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SAFEWALK_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install: data, CMake package, pkg-config (client/package/) --------------
# Each component installs its own targets; the shared data, the package
# files and safewalk.pc are installed here.
if(SAFEWALK_INSTALL)
  include(client/package/install.cmake)
endif()
