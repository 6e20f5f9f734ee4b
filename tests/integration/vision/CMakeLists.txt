find_package(nlohmann_json 3.11 REQUIRED)
armtrack_add_gtest(NAME vision_integration_tests SOURCES vision_node_test.cpp cli_test.cpp lookalike_node_test.cpp
                   LIBS armtrack_vision armtrack_live armtrack_io nlohmann_json::nlohmann_json TIMEOUT 180)

# The vision node on a real V4L2 device: vivid, the kernel's virtual camera, in a Debian kernel under
# qemu (this machine's kernel has no V4L2 test driver). Capture, the capture-time clock mapping,
# unplug and replug, SIGINT. Its own work dir: it runs beside the vcan VM test under ctest -j2.
add_test(NAME vision_node_v4l2_in_qemu
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-v4l2-test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                 ${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml ${CMAKE_BINARY_DIR}/v4l2-vm)
set_tests_properties(vision_node_v4l2_in_qemu PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
                     ENVIRONMENT "${ARMTRACK_TEST_ENV}")
target_include_directories(vision_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/tests/unit/io)
