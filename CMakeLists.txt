cmake_minimum_required(VERSION 3.25)
project(oops VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OOPS_SANITIZE "build with AddressSanitizer and UBSan" OFF)
option(OOPS_FUZZ "build the libFuzzer targets (needs clang)" OFF)
option(OOPS_BENCH "build the Google Benchmark targets" ON)
option(OOPS_SWITCH_DISPATCH "interpreter dispatch by switch instead of computed goto" OFF)

add_compile_options(-Wall -Wextra)
if(OOPS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
# MuJoCo 2.2.2 (libmujoco-dev); its CMake config needs libqhull-dev and the OpenGL dev files
find_package(mujoco REQUIRED)
# oops render: MuJoCo's renderer in a headless EGL context (libegl-dev, Mesa), PNG by libpng
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(PNG REQUIRED)

add_library(oops_core STATIC
  src/lang/language.cpp
  src/machine/tape.cpp
  src/machine/model.cpp
  src/machine/interpreter.cpp
  src/domains/registry.cpp
  src/domains/symmetry/symmetry.cpp
  src/domains/hanoi/hanoi.cpp
  src/domains/snake/snake.cpp
  src/domains/snake/world.cpp
  src/run/experiment.cpp
  src/run/exec.cpp
  src/run/run.cpp
  src/run/plot.cpp
  src/run/report.cpp
  src/run/scorecard.cpp
  src/run/replay.cpp
  src/run/bench.cpp
  src/run/sweep.cpp
  src/search/search.cpp
)
target_include_directories(oops_core PUBLIC src)
if(OOPS_SWITCH_DISPATCH)
  target_compile_definitions(oops_core PUBLIC OOPS_SWITCH_DISPATCH)
endif()
target_compile_definitions(oops_core PUBLIC OOPS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(oops_core PUBLIC nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads
                                PRIVATE mujoco::mujoco)

# pictures and videos of the snake (src/render/)
add_library(oops_render STATIC
  src/render/gl_context.cpp
  src/render/image.cpp
  src/render/snake_view.cpp
  src/render/video.cpp
  src/render/render.cpp
)
target_link_libraries(oops_render PUBLIC oops_core PRIVATE mujoco::mujoco OpenGL::EGL PNG::PNG)

add_executable(oops apps/oops/main.cpp)
target_link_libraries(oops PRIVATE oops_core oops_render CLI11::CLI11)
set_target_properties(oops PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
add_subdirectory(tests)
if(OOPS_BENCH)
  add_subdirectory(bench)
endif()
