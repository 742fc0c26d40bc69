# Examples of programs using the installed safewalk package. A separate
# project, not part of the main build:
#
#   cmake --install build --prefix $HOME/safewalk
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=$HOME/safewalk
#   cmake --build build-examples
#   $HOME/safewalk/bin/safewalk-server --domain 7 &
#   build-examples/minimal_robot --domain 7
cmake_minimum_required(VERSION 3.22)
project(safewalk_examples LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wshadow)

# safewalk::client brings the generated wire types (safewalk::idl), Fast DDS,
# Eigen and nlohmann_json.
find_package(safewalk CONFIG REQUIRED)

add_executable(minimal_robot minimal_robot.cpp)
target_link_libraries(minimal_robot PRIVATE safewalk::client)

add_executable(plan_listener plan_listener.cpp)
target_link_libraries(plan_listener PRIVATE safewalk::client)
