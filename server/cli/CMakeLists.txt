# safewalk::cli — what every executable's command line shares (header only):
# --version, and the exit statuses (0 done, 1 bad content, 2 bad usage).
add_library(safewalk_cli INTERFACE)
add_library(safewalk::cli ALIAS safewalk_cli)
target_include_directories(safewalk_cli INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(safewalk_cli INTERFACE safewalk::version CLI11::CLI11)
