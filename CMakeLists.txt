cmake_minimum_required(VERSION 3.25)
project(texflat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(TEXFLAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TEXFLAT_TESTS "Build the tests" ON)
option(TEXFLAT_BENCH "Build the benchmarks" ON)
option(TEXFLAT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; with ASan + UBSan)" OFF)

add_compile_options(-Wall -Wextra)
if(TEXFLAT_SANITIZE OR TEXFLAT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TEXFLAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TEXFLAT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Dependencies: Debian packages only (scripts/setup installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO package names /usr/include/opencv4 in its interface although texflat
# never uses OpenCV (and libopencv-dev is not installed): drop that directory.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()
find_package(PNG REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of batch inputs (pipeline/batch_manifest.h)
find_package(ZLIB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(draco REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(boost_headers 1.74 REQUIRED CONFIG)  # Boost.Graph's max flow (the atlas's overlap cuts)
find_package(embree 3 REQUIRED CONFIG)  # ray casting of the seams' visibility (target: embree)

# One static library per module (one job, one folder, one namespace: the folder's name);
# sources are the folder's own .cpp files, subfolders are modules of their own. Link
# dependencies are the modules whose headers the folder includes.
function(texflat_module name dir)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES OUTPUT_NAME texflat_${name} POSITION_INDEPENDENT_CODE ON
                        LINKER_LANGUAGE CXX)
endfunction()

texflat_module(mesh seams/mesh PUBLIC Eigen3::Eigen PRIVATE TBB::tbb)
texflat_module(seams seams PUBLIC mesh)
texflat_module(visibility seams/visibility PUBLIC mesh PRIVATE embree TBB::tbb)
texflat_module(abf abf PUBLIC mesh PRIVATE seams SuiteSparse::CHOLMOD Ceres::ceres TBB::tbb)
# Image formats other than PNG go through OpenImageIO in a module that io loads on first
# use (texture/io/oiio_module/oiio_module.h: its ~260 shared libraries cost a process about
# half a second to load); PNG, the format of every baked image, goes through libpng.
add_library(texflat_oiio MODULE texture/io/oiio_module/oiio_module.cpp)
target_include_directories(texflat_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(texflat_oiio PRIVATE OpenImageIO::OpenImageIO)
include(GNUInstallDirs)
set(TEXFLAT_OIIO_MODULE_INSTALLED "${CMAKE_INSTALL_FULL_LIBDIR}/texflat/$<TARGET_FILE_NAME:texflat_oiio>")
texflat_module(io texture/io PUBLIC mesh PRIVATE PNG::PNG ZLIB::ZLIB ${CMAKE_DL_LIBS} TinyGLTF::TinyGLTF
               tinyobjloader::tinyobjloader draco::draco nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(io PRIVATE TEXFLAT_OIIO_MODULE_BUILD="$<TARGET_FILE:texflat_oiio>"
                           TEXFLAT_OIIO_MODULE_INSTALLED="${TEXFLAT_OIIO_MODULE_INSTALLED}")
add_dependencies(io texflat_oiio)
texflat_module(atlas texture/atlas PUBLIC mesh PRIVATE TBB::tbb Boost::headers)
texflat_module(bake texture/bake PUBLIC mesh io PRIVATE TBB::tbb)
texflat_module(pipeline pipeline PUBLIC mesh seams visibility abf io atlas bake PRIVATE SuiteSparse::CHOLMOD nlohmann_json::nlohmann_json
               TBB::tbb OpenSSL::Crypto)
texflat_module(report pipeline/report PUBLIC pipeline mesh io bake PRIVATE nlohmann_json::nlohmann_json)
texflat_module(cli pipeline/cli PRIVATE pipeline report mesh abf io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(cli PRIVATE TEXFLAT_VERSION="${PROJECT_VERSION}")

add_executable(texflat pipeline/cli/main.cpp)
target_link_libraries(texflat PRIVATE cli pipeline)

# cmake --install: the libraries, the command, the headers (seams/ abf/ texture/ pipeline/
# with their subfolders under include/) and a CMake package with the targets texflat::<module>.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TEXFLAT_PACKAGE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/texflat")
foreach(folder seams abf texture pipeline)
  install(DIRECTORY ${folder}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${folder} FILES_MATCHING PATTERN "*.h")
endforeach()
set(TEXFLAT_MODULES mesh seams visibility abf io atlas bake pipeline report cli)
install(TARGETS ${TEXFLAT_MODULES} EXPORT texflatTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS texflat RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS texflat_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/texflat)
install(EXPORT texflatTargets NAMESPACE texflat:: DESTINATION ${TEXFLAT_PACKAGE_DIR})
configure_package_config_file(cmake/texflatConfig.cmake.in "${PROJECT_BINARY_DIR}/texflatConfig.cmake"
                              INSTALL_DESTINATION ${TEXFLAT_PACKAGE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/texflatConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/texflatConfig.cmake" "${PROJECT_BINARY_DIR}/texflatConfigVersion.cmake"
              cmake/FindCHOLMOD.cmake DESTINATION ${TEXFLAT_PACKAGE_DIR})

if(TEXFLAT_TESTS OR (TEXFLAT_BENCH AND NOT TEXFLAT_SANITIZE))
  add_subdirectory(tests/support)
endif()
if(TEXFLAT_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # Installs this build into a temporary prefix, builds examples/flatten_model against it
  # and checks the numbers it prints. Not in sanitizer builds: the installed libraries
  # would need the sanitizer runtime in the example's link.
  if(NOT TEXFLAT_SANITIZE)
    add_test(NAME install_example
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${PROJECT_BINARY_DIR}/install_example -P ${PROJECT_SOURCE_DIR}/tests/install_example.cmake)
    set_tests_properties(install_example PROPERTIES LABELS install TIMEOUT 600)
  endif()
endif()
if(TEXFLAT_BENCH AND NOT TEXFLAT_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(TEXFLAT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
