# libFuzzer harnesses, one per text parser and one for the archive reader on verified images
# (configure with -DSYNERGY_FUZZ=ON and clang; the whole build is then instrumented with
# -fsanitize=fuzzer-no-link,address). Run them with scripts/fuzz.sh.
foreach(parser bvh asf amc archive)
  add_executable(fuzz_${parser} fuzz_${parser}.cpp)
  target_include_directories(fuzz_${parser} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${parser} PRIVATE io archive)
  target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer,address)
endforeach()
