# metachron: the command-line client. `run`, `validate` and `export-lammps` work in-process
# (no daemon); the daemon commands (submit, status, ...) come with the server.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(metachron ${CLI_SOURCES})
target_link_libraries(metachron PRIVATE metachron_spec metachron_core spdlog::spdlog)
# `metachron plot` runs the Python package from the source tree (metachron.plot needs no stubs).
target_compile_definitions(metachron PRIVATE METACHRON_PYTHON_PACKAGE_DIR="${PROJECT_SOURCE_DIR}/clients/python")
# --decks looks here last, after METACHRON_REFERENCE_DIR and the fetch script's cache.
target_compile_definitions(metachron PRIVATE METACHRON_REFERENCE_DIR_BESIDE_CHECKOUT="${PROJECT_SOURCE_DIR}/../shared/reference")
# The daemon commands (submit, status, list, cancel, delete, results) live in remote/ and need
# the gRPC client; without the server build they answer with an error (remote/off/).
target_sources(metachron PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/remote/remote_args.cpp)
if(METACHRON_BUILD_SERVER)
  # `metachron optimize` needs the package with its generated stubs (proto/CMakeLists.txt).
  target_compile_definitions(metachron PRIVATE METACHRON_PYTHON_STUBS_DIR="${METACHRON_PYTHON_DIR}")
  file(GLOB CLI_REMOTE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/remote/*.cpp)
  list(REMOVE_ITEM CLI_REMOTE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/remote/remote_args.cpp)
  target_sources(metachron PRIVATE ${CLI_REMOTE_SOURCES})
  target_link_libraries(metachron PRIVATE metachron_wire metachron_grpc)
else()
  target_sources(metachron PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/remote/off/remote_off.cpp)
endif()
