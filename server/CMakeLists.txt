# The daemon metachrond and its pieces (docs/service.md "The daemon"; the wire library it shares
# with the CLI is ../wire):
#   metachrond_lib   the job engine over its two stores (a single daemon's SQLite index + frame files,
#                    a pool's PostgreSQL store), admission, service
#   metachron_pg_store  the pool's shared job store in PostgreSQL (libpq; issue 20)
#   metachrond       options, signals, health, reflection
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)  # the pool auth record's PBKDF2 (pool_auth.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

add_library(metachron_pg_store STATIC pg_store.cpp)
target_include_directories(metachron_pg_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_pg_store PUBLIC metachron_wire metachron_grpc PkgConfig::LIBPQ)

add_library(metachrond_lib STATIC
  admission.cpp work_pool.cpp auth.cpp job_engine.cpp job_engine_workers.cpp job_execution.cpp job_requests.cpp
  local_job_store.cpp options.cpp pool_auth.cpp pool_job_store.cpp service.cpp store.cpp)
target_link_libraries(metachrond_lib PUBLIC metachron_wire metachron_spec metachron_grpc metachron_pg_store SQLite::SQLite3
                      OpenSSL::Crypto spdlog::spdlog)

# --decks looks here last, after METACHRON_REFERENCE_DIR and the fetch script's cache.
target_compile_definitions(metachrond_lib PRIVATE METACHRON_REFERENCE_DIR_BESIDE_CHECKOUT="${PROJECT_SOURCE_DIR}/../shared/reference")

add_executable(metachrond main.cpp)
# grpc++_reflection registers itself from a static initializer: with --as-needed (Debian's
# default) the linker drops the library when nothing references it and reflection silently
# disappears, hence --no-as-needed around it.
target_link_libraries(metachrond PRIVATE metachrond_lib
  "-Wl,--no-as-needed" gRPC::grpc++_reflection "-Wl,--as-needed")
