# safewalk-bench-dds: state published -> plan received, minus the server's
# solve time, on loopback with safewalk-server as a separate process.
add_executable(safewalk-bench-dds bench_dds.cpp)
target_link_libraries(safewalk-bench-dds PRIVATE safewalk::client benchmark::benchmark)
target_compile_definitions(safewalk-bench-dds PRIVATE SAFEWALK_SERVER_BIN="$<TARGET_FILE:safewalk-server>")
add_dependencies(safewalk-bench-dds safewalk-server)
