# libFuzzer targets (OOPS_FUZZ=ON, clang only):
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DOOPS_FUZZ=ON -DOOPS_SANITIZE=ON -DOOPS_BENCH=OFF
#   ninja -C build-fuzz interpreter_fuzz
#   build-fuzz/tests/fuzz/interpreter_fuzz -max_total_time=300 build-fuzz/corpus
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OOPS_FUZZ=ON needs clang (configure with CXX=clang++)")
endif()

# The layers the harness uses again (lang up to the domains), with coverage instrumentation for
# the fuzzer (the layer libraries themselves stay plain, so that oops and oops_tests still link
# without the fuzzer runtime).
set(OOPS_CORE_SOURCES "")
foreach(layer lang machine experiment render domains)
  get_target_property(sources oops_${layer} SOURCES)
  list(TRANSFORM sources PREPEND ${PROJECT_SOURCE_DIR}/)
  list(APPEND OOPS_CORE_SOURCES ${sources})
endforeach()
add_library(oops_core_fuzz STATIC ${OOPS_CORE_SOURCES})
target_include_directories(oops_core_fuzz PUBLIC ${CMAKE_BINARY_DIR}/layers/domains)
target_compile_definitions(oops_core_fuzz PUBLIC OOPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(oops_core_fuzz PUBLIC nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
                                            mujoco::mujoco OpenGL::EGL PNG::PNG Threads::Threads)
target_compile_options(oops_core_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined)

add_executable(interpreter_fuzz interpreter_fuzz.cpp)
target_link_libraries(interpreter_fuzz PRIVATE oops_core_fuzz)
target_compile_options(interpreter_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(interpreter_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
