# libFuzzer targets (make fuzz): built with clang and -fsanitize=fuzzer,address,undefined, so that a
# crash, a sanitizer report or a broken invariant (std::abort) is a finding.
foreach(target crtrlog checkpoint tile_coder disco)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE nexting::critterbot)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(fuzz_${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
endforeach()
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE nexting::critterbot)
set_target_properties(fuzz_seeds PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
