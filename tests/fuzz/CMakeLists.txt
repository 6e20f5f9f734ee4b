# Fuzz harnesses (targets/NAME.cpp, one per parser that takes outside input), their seed corpora
# (corpus/NAME/) and every input that ever crashed one (regressions/NAME/).
#  - In ordinary builds (gcc, and the ASan build) each harness is linked with replay_main.cpp into
#    fuzz_replay_NAME, and ctest replays the seeds and the regressions through it (fuzz_replay.NAME).
#  - With -DARMTRACK_FUZZ=ON (clang) each becomes the libFuzzer executable armtrack-fuzz-NAME
#    (tools/fuzz.sh runs them).
set(FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# armtrack_fuzz_target(NAME LIBS...): the harness of targets/NAME.cpp.
function(armtrack_fuzz_target name)
  set(sources ${FUZZ_DIR}/targets/${name}.cpp ${FUZZ_DIR}/fuzz_support.cpp)
  if(ARMTRACK_FUZZ)
    set(exe armtrack-fuzz-${name})
    add_executable(${exe} ${sources})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} ${sources} ${FUZZ_DIR}/replay_main.cpp)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    set(inputs ${FUZZ_DIR}/corpus/${name})
    if(EXISTS ${FUZZ_DIR}/regressions/${name})
      list(APPEND inputs ${FUZZ_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay.${name} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${ARMTRACK_TEST_ENV}")
  endif()
  target_link_libraries(${exe} PRIVATE ${ARGN})
  armtrack_warnings(${exe})
endfunction()

armtrack_fuzz_target(dbc armtrack_imu)
armtrack_fuzz_target(candump armtrack_imu)
armtrack_fuzz_target(assembler armtrack_imu)
armtrack_fuzz_target(raw_table armtrack_imu)
armtrack_fuzz_target(imu_csv armtrack_io)
armtrack_fuzz_target(detections_csv armtrack_io)
armtrack_fuzz_target(states_csv armtrack_io)
armtrack_fuzz_target(camera_yaml armtrack_io)
armtrack_fuzz_target(subject_yaml armtrack_io)
armtrack_fuzz_target(session_import armtrack_store)
armtrack_fuzz_target(mcap_import armtrack_store)
armtrack_fuzz_target(dds_samples armtrack_live)
# frames.csv and colour_samples.csv are read by armtrack_vision; the fuzz build compiles only their
# reader instead of the whole vision library (OpenCV's imgproc, video, calib3d...).
if(ARMTRACK_FUZZ)
  add_library(armtrack_fuzz_vision_csv STATIC ${PROJECT_SOURCE_DIR}/vision/src/frames_csv.cpp)
  target_include_directories(armtrack_fuzz_vision_csv PUBLIC ${PROJECT_SOURCE_DIR}/vision/include)
  target_link_libraries(armtrack_fuzz_vision_csv PUBLIC opencv_core armtrack_estimator)
  set(vision_csv armtrack_fuzz_vision_csv)
else()
  set(vision_csv armtrack_vision)
endif()
armtrack_fuzz_target(frames_csv ${vision_csv})
armtrack_fuzz_target(colour_samples_csv ${vision_csv})
# The portal's request parsers (issue 15): the fuzz build compiles only portal/src/parse.cpp instead
# of the whole portal (Beast, OpenSSL, Argon2, PostgreSQL, DDS).
if(ARMTRACK_FUZZ)
  add_library(armtrack_fuzz_portal_parse STATIC ${PROJECT_SOURCE_DIR}/portal/src/parse.cpp)
  target_include_directories(armtrack_fuzz_portal_parse PUBLIC ${PROJECT_SOURCE_DIR}/portal/include)
  set(portal_parse armtrack_fuzz_portal_parse)
else()
  set(portal_parse armtrack_portal)
endif()
armtrack_fuzz_target(portal_request ${portal_parse})
