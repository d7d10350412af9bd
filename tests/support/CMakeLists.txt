# tests/support/: what the tests (and benchmarks) share, built once: where the data are,
# temporary folders, fixtures.
set(TEXFLAT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "optional: a larger corpus (data/) and the shared tools (tools/uveval) beside the repository")
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(test_support STATIC ${sources})
target_include_directories(test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(test_support PUBLIC mesh)
target_compile_definitions(test_support PRIVATE TEXFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           TEXFLAT_SHARED_DIR="${TEXFLAT_SHARED_DIR}")
