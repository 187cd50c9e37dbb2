# paper_checks: the paper's checks at full size on the presets (docs/validation.md).
add_executable(paper_checks paper_checks.cpp)
target_link_libraries(paper_checks PRIVATE metachron_spec)
