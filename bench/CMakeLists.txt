# paper_checks: the paper's checks at full size on the presets (docs/validation.md).
add_executable(paper_checks paper_checks.cpp)
target_link_libraries(paper_checks PRIVATE metachron_validation)

# Explicit steps per second on the 20-cilium crawling robot, 1 and 2 threads, with and without
# contact, as ratios against the reference LAMMPS figures: build/bench/bench_explicit [REF_DIR] [steps]
add_executable(bench_explicit bench_explicit.cpp)
target_link_libraries(bench_explicit PRIVATE metachron_core)

# One field cycle of a crawling preset with each solver (docs/solvers.md):
# build/bench/bench_solvers [REF_DIR] [--period-s P] ...
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE metachron_validation)

# Where the implicit solver spends its time, window by window (docs/solvers.md):
# build/bench/implicit_profile [REF_DIR] [--preset NAME] [--period-s P] [--duration-s D] ...
add_executable(implicit_profile implicit_profile.cpp)
target_link_libraries(implicit_profile PRIVATE metachron_validation)

# Factorization and solve cost of the implicit tangent, double vs single precision (docs/solvers.md):
# build/bench/tangent_factor [REF_DIR] [--preset NAME] [--h-ms H]
add_executable(tangent_factor tangent_factor.cpp)
target_link_libraries(tangent_factor PRIVATE metachron_validation)

# The decks' noisy regime, single-rate against multi-rate explicit steps, 1 and 2 threads
# (docs/solvers.md): build/bench/bench_noisy [REF_DIR] [--window-ms W] [--settle-ms S]
add_executable(bench_noisy bench_noisy.cpp)
target_link_libraries(bench_noisy PRIVATE metachron_validation)


# What each kind of non-uniform field source costs a step of the crawler, against the uniform
# field alone in the same run (docs/fields.md, "Cost"): build/bench/bench_fields [--duration-s S]
add_executable(bench_fields bench_fields.cpp)
target_link_libraries(bench_fields PRIVATE metachron_spec)
