# The physics core: a plain C++ library (Eigen, OpenMP; no protobuf, no gRPC). The JobSpec
# boundary, which links protobuf, is the library of spec/ above it.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(metachron_core STATIC ${CORE_SOURCES})
target_include_directories(metachron_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
