armtrack_add_gtest(NAME vision_unit_tests
                   SOURCES colour_model_test.cpp tracker_test.cpp calibration_test.cpp bad_inputs_test.cpp
                           band_geometry_test.cpp overlay_test.cpp camera_device_test.cpp
                           lookalike_test.cpp
                   LIBS armtrack_vision TIMEOUT 300)
