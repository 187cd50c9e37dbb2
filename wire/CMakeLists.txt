# metachron_wire: the API's messages to and from the core's (frames, summaries; all SI), the
# frame-record file with its CRC-32C, shared by the daemon and the CLI's `results` (its
# resumable download), so that no client includes the server's code.
add_library(metachron_wire STATIC wire.cpp crc32c.cpp frame_log.cpp)
target_include_directories(metachron_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metachron_wire PUBLIC metachron_core metachron_grpc)
