# Generates the C++ of the ROS 2 message IDL files (cmake -P script, run by
# CMakeLists.txt beside it).
#
# fastddsgen 2.3 writes every file an IDL includes into one flat output
# folder, while the generated headers include each other as
# "<pkg>/msg/<Name>.h". So the top-level messages are generated each into a
# work folder of its own, and every message's four files are then copied to
# OUT_DIR/<pkg>/msg/.
#
# Variables: FASTDDSGEN, IDL_ROOT, OUT_DIR, TOPS and MESSAGES (";"-lists of
# paths relative to IDL_ROOT, as "nav_msgs/msg/Path.idl").
foreach(top IN LISTS TOPS)
  get_filename_component(name ${top} NAME_WE)
  set(work ${OUT_DIR}/_work/${name})
  file(REMOVE_RECURSE ${work})
  file(MAKE_DIRECTORY ${work})
  # -typeros2: type names as rmw_fastrtps registers them (pkg::msg::dds_::Name_).
  execute_process(
    COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -I ${IDL_ROOT} -d ${work} ${IDL_ROOT}/${top}
    WORKING_DIRECTORY ${IDL_ROOT}
    RESULT_VARIABLE rc
    OUTPUT_VARIABLE out
    ERROR_VARIABLE out)
  if(NOT rc EQUAL 0 OR out MATCHES "[Ee]rror|Exception")
    message(FATAL_ERROR "fastddsgen failed on ${top}:\n${out}")
  endif()
  list(APPEND works ${work})
endforeach()

foreach(msg IN LISTS MESSAGES)
  get_filename_component(name ${msg} NAME_WE)
  get_filename_component(dir ${msg} DIRECTORY)
  set(found "")
  foreach(work IN LISTS works)
    if(EXISTS ${work}/${name}PubSubTypes.cxx)
      set(found ${work})
      break()
    endif()
  endforeach()
  if(found STREQUAL "")
    message(FATAL_ERROR "${msg}: no top-level message includes it (add it to TOPS)")
  endif()
  file(MAKE_DIRECTORY ${OUT_DIR}/${dir})
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
    execute_process(COMMAND ${CMAKE_COMMAND} -E copy
                    ${found}/${name}${suffix} ${OUT_DIR}/${dir}/${name}${suffix})
  endforeach()
endforeach()
