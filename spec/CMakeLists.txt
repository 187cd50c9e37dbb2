# metachron_spec: JobSpec (protobuf) <-> JSON files, --set overrides, validation, and the
# translation to the core's Scene. Kept out of metachron_core so that the core never links
# protobuf; the CLI and the daemon link this.
file(GLOB SPEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(metachron_spec STATIC ${SPEC_SOURCES})
target_include_directories(metachron_spec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_spec PUBLIC metachron_core metachron_proto)
