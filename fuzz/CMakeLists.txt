# libFuzzer targets (issue 21): the JobSpec JSON parser + validator + translator, the LAMMPS
# data-file reader and the frame-record file reader. Built only in a clang configuration of its
# own (scripts/fuzz.sh): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DMETACHRON_FUZZ=ON.
# Everything of ours is compiled with ASan + UBSan + the fuzzer's coverage; the targets link
# libFuzzer's main. A crash found becomes a regression input in fuzz/regressions/<target>/,
# which tests/fuzz/replay_main.cpp replays in the ordinary (GCC) build (FuzzRegressions.*); a
# LAMMPS data file becomes a string in a unit test instead (no data files in the repository).
foreach(target fuzz_jobspec fuzz_lammps_data fuzz_frame_log)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_jobspec PRIVATE metachron_spec)
target_link_libraries(fuzz_lammps_data PRIVATE metachron_core)
# The frame file reader without the gRPC runtime: its two sources and the Frame message.
target_sources(fuzz_frame_log PRIVATE ${PROJECT_SOURCE_DIR}/wire/frame_log.cpp ${PROJECT_SOURCE_DIR}/wire/crc32c.cpp)
target_include_directories(fuzz_frame_log PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_frame_log PRIVATE metachron_grpc)

# The seed inputs (a plain program, though built with the same flags).
add_executable(make_fuzz_seeds make_seeds.cpp ${PROJECT_SOURCE_DIR}/wire/frame_log.cpp
               ${PROJECT_SOURCE_DIR}/wire/crc32c.cpp)
target_include_directories(make_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(make_fuzz_seeds PRIVATE metachron_spec metachron_grpc)
