find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module: tests/<folder>/*_test.cpp mirrors the module's folder
# (tests/seams/mesh/ tests the mesh module, tests/texture/io/ the io module, ...).
# Test files come from data/ (tests/support/data.h); TEXFLAT_SHARED_DIR adds a larger corpus
# and the shared tools.
set(test_modules mesh:seams/mesh seams:seams visibility:seams/visibility abf:abf io:texture/io atlas:texture/atlas bake:texture/bake
                 pipeline:pipeline report:pipeline/report cli:pipeline/cli)
set(extra_abf seams)
set(extra_io PNG::PNG)  # a test writes an interlaced PNG, which texflat never does
set(extra_visibility seams)
set(extra_atlas bake)
set(extra_bake atlas)
set(extra_report abf seams)
set(extra_cli mesh)
foreach(entry ${test_modules})
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 module)
  list(GET entry 1 folder)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp")
  if(sources)
    add_executable(${module}_tests ${sources})
    target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    # Besides its module a test links the modules it checks against (e.g. atlas tests rasterize).
    target_link_libraries(${module}_tests PRIVATE ${module} ${extra_${module}} test_support GTest::gtest_main
                          nlohmann_json::nlohmann_json)
    target_compile_definitions(${module}_tests PRIVATE
      TEXFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      TEXFLAT_BINARY="$<TARGET_FILE:texflat>"
      TEXFLAT_VERSION="${PROJECT_VERSION}")
    if(module STREQUAL "pipeline" OR module STREQUAL "cli")
      add_dependencies(${module}_tests texflat)  # their tests run the command line
    endif()
    gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# texflat batch --slurm on a one-node Slurm it starts as root (tests/pipeline/slurm/).
add_test(NAME slurm_array COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/slurm/slurm_array_test.sh
                                  $<TARGET_FILE:texflat> ${PROJECT_SOURCE_DIR} ${TEXFLAT_SHARED_DIR})
set_tests_properties(slurm_array PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE LABELS slurm)
