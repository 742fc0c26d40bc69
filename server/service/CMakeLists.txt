# safewalk::service — the DDS node (ServerApp) and safewalk-server: the
# planner behind the client library's topics, with the map loader.

add_library(safewalk_service STATIC src/server_app.cpp)
add_library(safewalk::service ALIAS safewalk_service)
target_include_directories(safewalk_service PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The default config is the data directory's server.yaml (safewalk::paths).
target_link_libraries(safewalk_service PUBLIC safewalk::planner safewalk::client
  PRIVATE safewalk::obstacles safewalk::paths safewalk::version)

add_executable(safewalk-server src/main.cpp)
target_link_libraries(safewalk-server PRIVATE safewalk::service safewalk::cli Threads::Threads)

if(SAFEWALK_INSTALL)
  install(TARGETS safewalk-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
