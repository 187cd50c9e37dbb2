include(GoogleTest)
# Core tests: unit tests and reference parity (they read METACHRON_REFERENCE_DIR).
file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE metachron_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE
  METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Spec tests: JSON, --set overrides, validation, translation to the Scene (metachron_spec).
file(GLOB SPEC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spec/*.cpp)
add_executable(spec_tests ${SPEC_TEST_SOURCES})
target_link_libraries(spec_tests PRIVATE metachron_spec GTest::gtest_main)
target_compile_definitions(spec_tests PRIVATE
  METACHRON_REFERENCE_DIR="${METACHRON_REFERENCE_DIR}"
  METACHRON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spec_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
