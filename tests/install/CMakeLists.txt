# The installed package as a user sees it (LABELS install dds slow): the build
# installed to a temporary prefix, examples/ built against it as a separate
# project and run against the installed safewalk-server; a program compiled
# with `pkg-config --cflags --libs safewalk`; a parent project that adds the
# source tree with add_subdirectory and builds a client program.
# The data directory's rules (quick, no DDS).
safewalk_add_test(test_paths_data_dir
  SOURCES test_data_dir.cpp
  LIBS safewalk::paths
  LABELS install)

find_program(SAFEWALK_TEST_CCACHE ccache)
find_program(SAFEWALK_TEST_PKG_CONFIG pkg-config REQUIRED)
safewalk_add_test(test_install_package
  SOURCES test_install.cpp
  LIBS safewalk::client
  LABELS install dds slow)
target_include_directories(test_install_package PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)
target_compile_definitions(test_install_package PRIVATE
  SAFEWALK_CMAKE="${CMAKE_COMMAND}"
  SAFEWALK_CXX="${CMAKE_CXX_COMPILER}"
  SAFEWALK_CCACHE="${SAFEWALK_TEST_CCACHE}"
  SAFEWALK_PKG_CONFIG="${SAFEWALK_TEST_PKG_CONFIG}"
  SAFEWALK_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/scratch")
# Everything `cmake --install` installs must be built first.
add_dependencies(test_install_package safewalk-server safewalk-sim safewalk-eval safewalk-listen safewalk-mapgen
  safewalk_maps safewalk_client safewalk_idl safewalk_paths)
