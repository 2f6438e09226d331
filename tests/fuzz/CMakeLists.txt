# libFuzzer harnesses (issue 32), built only with -DCRATER_FUZZ=ON and clang (deploy/fuzz.sh):
# the whole tree is then compiled with AddressSanitizer, UBSan and libFuzzer's coverage.
foreach(harness fuzz_spec_json fuzz_event_log)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE crater_spec crater_engine)
  target_compile_options(${harness} PRIVATE ${CRATER_WARNINGS})
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
