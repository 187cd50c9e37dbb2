# The physics core: a plain C++ library (Eigen, OpenMP, no gRPC, no protobuf).
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# core/spec/ translates the protobuf JobSpec into a Scene; it is its own library so that the
# core never links protobuf.
file(GLOB_RECURSE SPEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spec/*.cpp)
if(SPEC_SOURCES)
  list(REMOVE_ITEM CORE_SOURCES ${SPEC_SOURCES})
endif()
add_library(metachron_core STATIC ${CORE_SOURCES})
target_include_directories(metachron_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

add_subdirectory(spec)
