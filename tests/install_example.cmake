# ctest install_example: `cmake --install` of the build into a fresh prefix, then
# examples/flatten_model configured and built against that prefix alone (find_package
# through CMAKE_PREFIX_PATH), run, and its numbers checked.
# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_example.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_example: ${var} not set")
  endif()
endforeach()

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "install_example: ${name} failed (${code})\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
step(install ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(file include/seams/mesh/mesh.h include/abf/flatten.h include/texture/atlas/pack_charts.h
             include/texture/bake/bake.h include/pipeline/run.h include/pipeline/cli/cli.h
             bin/texflat)
  if(NOT EXISTS "${prefix}/${file}")
    message(FATAL_ERROR "install_example: ${file} not installed")
  endif()
endforeach()

step(configure ${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/flatten_model" -B "${WORK_DIR}/build"
     -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
step(build ${CMAKE_COMMAND} --build "${WORK_DIR}/build" -j2)
step(run "${WORK_DIR}/build/flatten_model")
message(STATUS "flatten_model:\n${step_output}")

# The built-in spiky sphere at 3 subdivisions: 1280 faces, its six horn tips selected, one
# chart, no flipped triangle, ABF++ converged.
foreach(expected "faces 1280" "selected_nodes 6" "flattened_charts 1" "flips 0" "method abf")
  if(NOT step_output MATCHES "(^|\n)${expected}\n")
    message(FATAL_ERROR "install_example: expected the line '${expected}'\n${step_output}")
  endif()
endforeach()
string(REGEX MATCH "stretch_l2 ([0-9.]+)" _ "${step_output}")
if(NOT CMAKE_MATCH_1 OR CMAKE_MATCH_1 GREATER 1.1)
  message(FATAL_ERROR "install_example: L2 stretch '${CMAKE_MATCH_1}' not in [1, 1.1]")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
