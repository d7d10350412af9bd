# A project outside texflat that uses its installed CMake package:
#   cmake -S examples/flatten_model -B build-example -DCMAKE_PREFIX_PATH=<texflat prefix>
cmake_minimum_required(VERSION 3.25)
project(flatten_model LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(texflat 0.1 REQUIRED)

add_executable(flatten_model main.cpp)
target_link_libraries(flatten_model PRIVATE texflat::pipeline)
