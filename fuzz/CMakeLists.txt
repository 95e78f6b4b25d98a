# libFuzzer targets: configure with CC=clang CXX=clang++ -DVOLSCENE_FUZZERS=ON -DVOLSCENE_SANITIZE=ON.
file(GLOB VOLSCENE_FUZZ_SOURCES CONFIGURE_DEPENDS *.cpp)
foreach(source ${VOLSCENE_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(fuzz_${name} ${source})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE volscene)
endforeach()
