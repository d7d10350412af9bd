find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module: tests/<module>/*_test.cpp.
# Tests find the shared corpus through TEXFLAT_SHARED_DIR (skipped when absent).
set(TEXFLAT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "shared models and tools")
foreach(module seams abf texture pipeline)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
  if(sources)
    add_executable(${module}_tests ${sources})
    target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${module}_tests PRIVATE ${module} GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(${module}_tests PRIVATE
      TEXFLAT_SHARED_DIR="${TEXFLAT_SHARED_DIR}"
      TEXFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      TEXFLAT_BINARY="$<TARGET_FILE:texflat>")
    if(module STREQUAL "pipeline")
      add_dependencies(${module}_tests texflat)  # its tests run the command line
    endif()
    gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()
