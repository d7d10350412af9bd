# libFuzzer targets (TEXFLAT_FUZZ, clang only; scripts/fuzz builds and runs them): one per
# reader and one for the chain from a tiny mesh to its refined layout.
add_library(fuzz_support STATIC fuzz_support.cpp)
target_include_directories(fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_support PUBLIC io)
foreach(target gltf glb obj ply off)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE fuzz_support)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_chain fuzz_chain.cpp)
target_include_directories(fuzz_chain PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_chain PRIVATE pipeline io)
target_link_options(fuzz_chain PRIVATE -fsanitize=fuzzer)
