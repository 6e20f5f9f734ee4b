# armtrack_io: the offline session folder (CSV + OpenCV FileStorage YAML), the session simulator and
# the evaluation metrics. Links the estimator (types, camera model), OpenCV core (cv::FileStorage, to
# write the YAML files), libyaml (to read them) and
# nlohmann-json (eval --json) only: this link list is the rule.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(armtrack_io STATIC ${IO_SOURCES})
target_include_directories(armtrack_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)
target_link_libraries(armtrack_io PUBLIC armtrack_estimator PRIVATE opencv_core nlohmann_json::nlohmann_json
                                                                 PkgConfig::LIBYAML)
armtrack_warnings(armtrack_io)
