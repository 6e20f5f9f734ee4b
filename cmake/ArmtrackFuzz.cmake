# -DARMTRACK_FUZZ=ON: the libFuzzer build (clang only). Every library the fuzz targets link is
# compiled with coverage for libFuzzer and with AddressSanitizer + UndefinedBehaviorSanitizer; the
# targets themselves link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt). Nothing else is built.
# -O1, as OSS-Fuzz builds: without an optimisation level (the build type Fuzz has none) every Eigen
# expression and std::string_view::operator[] is a call, and the targets ran 5-20 times slower.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ARMTRACK_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14 "
                      "-DCMAKE_C_COMPILER=clang-14, got ${CMAKE_CXX_COMPILER_ID}")
endif()
add_compile_options(-O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -gline-tables-only)
add_link_options(-fsanitize=address,undefined)
