# metachron: the command-line client. `run`, `validate` and `export-lammps` work in-process
# (no daemon); the daemon commands (submit, status, ...) come with the server.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(metachron ${CLI_SOURCES})
target_link_libraries(metachron PRIVATE metachron_spec metachron_core spdlog::spdlog)
