# safewalk::service — the DDS node (ServerApp) and safewalk-server: the
# planner behind the client library's topics, with the map loader.

add_library(safewalk_service STATIC src/server_app.cpp)
add_library(safewalk::service ALIAS safewalk_service)
target_include_directories(safewalk_service PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_service PUBLIC safewalk::planner safewalk::client
  PRIVATE safewalk::obstacles safewalk::version)
target_compile_definitions(safewalk_service PRIVATE
  SAFEWALK_DEFAULT_SERVER_CONFIG="${SAFEWALK_SOURCE_CONFIG_DIR}/server.yaml")

add_executable(safewalk-server src/main.cpp)
target_link_libraries(safewalk-server PRIVATE safewalk::service safewalk::cli Threads::Threads)
