# The paper checks as a library (docs/validation.md): presets run the way the paper's figures
# need them (paper_runs.h), the field period's overrides stated once (field_sets.h), the finished
# runs a resumed study reads back (run_store.h), the seed-scatter rule (seed_scatter.h) and the
# gait statistics (gait.h). Header-only; bench/paper_checks is its command line and the physics
# tests link it. The product (core, spec, server, clients) never does.
add_library(metachron_validation INTERFACE)
target_include_directories(metachron_validation INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_validation INTERFACE metachron_spec)
