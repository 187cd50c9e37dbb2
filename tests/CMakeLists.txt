include(GoogleTest)
# Core tests: unit tests and reference parity (they read METACHRON_REFERENCE_DIR).
file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE metachron_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE
  METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
