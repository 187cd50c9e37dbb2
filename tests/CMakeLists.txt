include(GoogleTest)
# Threads that wait sleep instead of spinning: with another process on the machine, OpenMP's
# spinning barriers make a two-thread run up to ~100x slower (docs/solvers.md), and tests must
# not depend on what else runs. Results do not depend on it.
set(METACHRON_TEST_ENV "OMP_WAIT_POLICY=passive")
# Core tests: unit tests and reference parity (they read METACHRON_REFERENCE_DIR).
file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE metachron_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE
  METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${METACHRON_TEST_ENV}")

# Spec tests: JSON, --set overrides, validation, translation to the Scene (metachron_spec).
file(GLOB SPEC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spec/*.cpp)
add_executable(spec_tests ${SPEC_TEST_SOURCES})
target_link_libraries(spec_tests PRIVATE metachron_spec GTest::gtest_main)
target_compile_definitions(spec_tests PRIVATE
  METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}"
  METACHRON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spec_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${METACHRON_TEST_ENV}")

# Service tests (tests/service/): metachrond started as a child process on 127.0.0.1 with a
# port it picks itself, a private data directory per test; each test is bounded in time.
if(METACHRON_BUILD_SERVER)
  find_package(gRPC CONFIG REQUIRED)  # imported targets are per directory
  # grpc.health.v1 and grpc.reflection.v1alpha client stubs (Debian ships neither .proto).
  set(_svc_gen ${CMAKE_CURRENT_BINARY_DIR}/service_gen)
  set(_svc_protos health_min reflection_min)
  set(_svc_gen_files)
  foreach(_p ${_svc_protos})
    set(_o ${_svc_gen}/tests/service/proto/${_p})
    list(APPEND _svc_gen_files ${_o}.pb.cc ${_o}.pb.h ${_o}.grpc.pb.cc ${_o}.grpc.pb.h)
    add_custom_command(
      OUTPUT ${_o}.pb.cc ${_o}.pb.h ${_o}.grpc.pb.cc ${_o}.grpc.pb.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_svc_gen}
      COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR} --cpp_out=${_svc_gen} --grpc_out=${_svc_gen}
        --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
        ${PROJECT_SOURCE_DIR}/tests/service/proto/${_p}.proto
      DEPENDS ${PROJECT_SOURCE_DIR}/tests/service/proto/${_p}.proto protobuf::protoc gRPC::grpc_cpp_plugin
      VERBATIM)
  endforeach()
  add_library(service_test_protos STATIC ${_svc_gen_files})
  target_include_directories(service_test_protos SYSTEM PUBLIC ${_svc_gen})
  target_link_libraries(service_test_protos PUBLIC gRPC::grpc++)
  target_compile_options(service_test_protos PRIVATE -w)

  file(GLOB SERVICE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp)
  add_executable(service_tests ${SERVICE_TEST_SOURCES})
  target_link_libraries(service_tests PRIVATE metachrond_lib metachron_wire metachron_spec service_test_protos GTest::gtest_main)
  target_compile_definitions(service_tests PRIVATE
    METACHROND_PATH="$<TARGET_FILE:metachrond>"
    METACHRON_CLI_PATH="$<TARGET_FILE:metachron>"
    METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}")
  add_dependencies(service_tests metachrond metachron)
  gtest_discover_tests(service_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 ENVIRONMENT "${METACHRON_TEST_ENV}")

  # A pool of daemons on one throwaway PostgreSQL store (tests/pool/daemons/; issue 20).
  file(GLOB POOL_DAEMON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pool/daemons/*.cpp)
  add_executable(pool_daemon_tests ${POOL_DAEMON_TEST_SOURCES} service/harness.cpp)
  target_link_libraries(pool_daemon_tests PRIVATE metachron_wire metachron_spec metachron_pg_store service_test_protos
    GTest::gtest_main)
  target_include_directories(pool_daemon_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(pool_daemon_tests PRIVATE
    METACHROND_PATH="$<TARGET_FILE:metachrond>"
    METACHRON_CLI_PATH="$<TARGET_FILE:metachron>"
    METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}")
  add_dependencies(pool_daemon_tests metachrond metachron)
  gtest_discover_tests(pool_daemon_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS pool
    ENVIRONMENT "${METACHRON_TEST_ENV}")

  # Python client (tests/python/): two daemons, a sweep of three jobs; Debian's /usr/bin/python3
  # with python3-grpcio and python3-protobuf.
  add_test(NAME PythonSweepOverTwoDaemons
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_sweep.py)
  set_tests_properties(PythonSweepOverTwoDaemons PROPERTIES TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${METACHRON_PYTHON_DIR};METACHROND=$<TARGET_FILE:metachrond>;METACHRON_REFERENCE_DIR=${METACHRON_REFERENCE_DIR}")
  # `pip install ./clients/python` into a fresh venv, then examples/first_notebook.ipynb executed
  # on its kernel against a local daemon (Debian's python3-venv, python3-nbconvert, python3-ipykernel).
  add_test(NAME PythonNotebookRunsTopToBottom
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_notebook.py)
  set_tests_properties(PythonNotebookRunsTopToBottom PROPERTIES TIMEOUT 600
    ENVIRONMENT "METACHROND=$<TARGET_FILE:metachrond>;${METACHRON_TEST_ENV}")
  # The same sweep submitted to a pool of three daemons on one throwaway PostgreSQL (issue 20).
  add_test(NAME PythonSweepOverAPool
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_pool_sweep.py)
  set_tests_properties(PythonSweepOverAPool PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS pool
    ENVIRONMENT "PYTHONPATH=${METACHRON_PYTHON_DIR};METACHROND=$<TARGET_FILE:metachrond>")
  # `metachron optimize` on a cheap study (tests/python/test_optimize.py): Debian's python3-optuna.
  add_test(NAME PythonOptimizeStudies COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_optimize.py)
  set_tests_properties(PythonOptimizeStudies PROPERTIES TIMEOUT 600 ENVIRONMENT "METACHRON=$<TARGET_FILE:metachron>")
  # Its trials as jobs on a pool of two daemons, the study in the pool's PostgreSQL (python3-psycopg2).
  add_test(NAME PythonOptimizeOverAPool COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_optimize_pool.py)
  set_tests_properties(PythonOptimizeOverAPool PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS pool
    ENVIRONMENT "PYTHONPATH=${METACHRON_PYTHON_DIR};METACHROND=$<TARGET_FILE:metachrond>;METACHRON=$<TARGET_FILE:metachron>")
endif()

# deploy/'s files secure by default (tests/python/test_deploy.py): Debian's python3-yaml.
add_test(NAME DeployIsSecureByDefault COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_deploy.py)

# `metachron plot` on a small real run (tests/python/test_plot.py): Debian's /usr/bin/python3
# with python3-matplotlib and python3-numpy.
# The floor-analysis scripts on a synthetic run with a known friction law (no build needed).
add_test(NAME FloorScripts.ReadTheLawFromTheIntervalMeans COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_floor_scripts.py)
add_test(NAME PythonPlotOfARealRun COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_plot.py)
set_tests_properties(PythonPlotOfARealRun PROPERTIES TIMEOUT 300 ENVIRONMENT "METACHRON=$<TARGET_FILE:metachron>")

# The first job's .vtu files read back with VTK's own reader (tests/python/test_vtk.py): Debian's
# python3-vtk9.
add_test(NAME PythonVtkOfTheFirstJob COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_vtk.py)
set_tests_properties(PythonVtkOfTheFirstJob PROPERTIES TIMEOUT 300
  ENVIRONMENT "METACHRON=$<TARGET_FILE:metachron>;EXAMPLE=${PROJECT_SOURCE_DIR}/examples/first_cycle.json")

# scripts/fetch-reference.sh on a local copy of the upstream layout (tests/scripts/).
add_test(NAME FetchReferenceMapsAndChecksTheDecks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_fetch_reference.sh
    ${PROJECT_SOURCE_DIR}/scripts/fetch-reference.sh ${METACHRON_REFERENCE_DIR})
set_tests_properties(FetchReferenceMapsAndChecksTheDecks PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# scripts/study.sh: a run archived, restored elsewhere and resumed ends as a run never moved.
add_test(NAME StudyArchiveResumesOnAnotherMachine
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_study.sh
    ${PROJECT_SOURCE_DIR}/scripts/study.sh $<TARGET_FILE:metachron> ${PROJECT_SOURCE_DIR}/examples/first_cycle.json)
set_tests_properties(StudyArchiveResumesOnAnotherMachine PROPERTIES TIMEOUT 120)

# The paper's qualitative results (tip path shapes, wave direction) on reduced sizes, each test
# under a minute on one core; the full-size runs are bench/paper_checks (docs/validation.md).
file(GLOB PHYSICS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
add_executable(physics_tests ${PHYSICS_TEST_SOURCES})
target_link_libraries(physics_tests PRIVATE metachron_validation GTest::gtest_main)
gtest_discover_tests(physics_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS physics ENVIRONMENT "${METACHRON_TEST_ENV}")

# docs/paper.md is what scripts/paper_page.py makes of results/paper_checks.json (issue 36).
add_test(NAME PaperPage.MatchesItsData COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/paper_page.py --check)
# docs/validation.md's design-mode table is what the runs in results/runs/design-mode/ give (issue 34).
add_test(NAME DesignTable.MatchesItsRuns COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/design_table.py --check)
# docs/fields.md's magnet-drag tables are what the runs in results/runs/magnet-*-design-* give (issue 38).
add_test(NAME MagnetDragTables.MatchTheirRuns COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/magnet_drag.py --check)
# The committed results name no machine's paths (results/README.md).
add_test(NAME Results.HoldNoMachinePaths COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/machine_paths.py --check)
# README's timings table is what the runs in results/runs/ measured (issue 36).
add_test(NAME ReadmeTimings.AreTheRunsOwn COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/timings_table.py --check)
# docs/figures/ is what `metachron plot results --out docs/figures` draws from results/ (issue 36).
if(METACHRON_BUILD_SERVER)
  add_test(NAME PaperFigures.DrawnFromTheCommittedData
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_paper_figures.py)
  set_tests_properties(PaperFigures.DrawnFromTheCommittedData PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${METACHRON_PYTHON_DIR};MPLBACKEND=Agg")
endif()

# The fuzz targets (fuzz/, run by scripts/fuzz.sh with clang) replayed in this build on the
# inputs that once crashed them (fuzz/regressions/<target>/) and, for the spec, the examples.
# The data-file target's finds are not kept as files (the repository holds no LAMMPS data
# files): they are the strings of LammpsIo.HeaderCountsAndIdsAreBoundedBeforeAnythingIsAllocated.
set(_fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
add_executable(fuzz_replay_jobspec ${_fuzz_dir}/fuzz_jobspec.cpp fuzz/replay_main.cpp)
target_link_libraries(fuzz_replay_jobspec PRIVATE metachron_spec)
add_test(NAME FuzzRegressions.jobspec
  COMMAND fuzz_replay_jobspec ${_fuzz_dir}/regressions/fuzz_jobspec ${PROJECT_SOURCE_DIR}/examples)
if(METACHRON_BUILD_SERVER)
  add_executable(fuzz_replay_frame_log ${_fuzz_dir}/fuzz_frame_log.cpp fuzz/replay_main.cpp)
  target_link_libraries(fuzz_replay_frame_log PRIVATE metachron_wire)
  add_test(NAME FuzzRegressions.frame_log COMMAND fuzz_replay_frame_log ${_fuzz_dir}/regressions/fuzz_frame_log)
endif()
set_tests_properties(FuzzRegressions.jobspec PROPERTIES TIMEOUT 120
  ENVIRONMENT "${METACHRON_TEST_ENV}")

# The pool's shared job store against a throwaway PostgreSQL server (tests/common/pg_server.h);
# metachron_pg_store is the server's, so without the server there is no pool to test.
if(METACHRON_BUILD_SERVER)
  file(GLOB POOL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pool/*.cpp)
  add_executable(pool_tests ${POOL_TEST_SOURCES})
  target_link_libraries(pool_tests PRIVATE metachron_pg_store GTest::gtest_main)
  target_include_directories(pool_tests PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(pool_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS pool ENVIRONMENT "${METACHRON_TEST_ENV}")
endif()
