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
option(OOPS_PYTHON "build the Python package (python/, needs pybind11)" ON)
option(OOPS_MPI "the MPI phase backend (docs/cluster.md), if an MPI library is found" ON)

add_compile_options(-Wall -Wextra -Wshadow)
# GCC's -Wconversion: narrowing (int64 to int, integer to double) is written out where meant.
# Not clang's (the libFuzzer build), whose -Wconversion also takes in -Wsign-conversion.
# -Wno-restrict: GCC 12 warns falsely in libstdc++'s std::string copies at -O3 (language.cpp,
# sweep.cpp: "accessing 9223372036854775810 or more bytes").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wconversion -Wno-restrict)
endif()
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
# the examples domain reads gzipped data files (the PSB1 datasets ship as .json.gz)
find_package(ZLIB REQUIRED)
# tinyxml2 (libtinyxml2-dev): the snake domain edits a model's MJCF attributes before MuJoCo loads it
find_package(tinyxml2 REQUIRED)
# the Python package (python/, docs/python.md): pybind11 from Debian (pybind11-dev), optional
set(OOPS_PYTHON_PIC OFF)
if(OOPS_PYTHON AND NOT OOPS_FUZZ)
  # Debian's Python, whose packages (python3-pybind11, python3-pytest) the module is built and
  # tested with, before any other python3 on the PATH (pyenv, conda); -DPython3_EXECUTABLE=...
  # chooses another
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND AND Python3_FOUND)
    set(OOPS_PYTHON_PIC ON)
    # position-independent layers for the module's shared object; no semantic interposition, so
    # that the compiler may still inline and call directly what -fPIC would route through the PLT
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options(-fno-semantic-interposition)
    endif()
  else()
    message(STATUS "oops: pybind11 or Python 3 not found: the Python package is not built")
  endif()
endif()

# The layers, lowest first. Each is one library that links only the layers below it (DEPENDS)
# and sees only their headers: its include root, build/layers/<layer>/, holds links to src/<l> for
# itself and each layer it depends on (directly or not), so that a backward #include is not found
# and the build fails. scripts/check-layers.sh (the ctest `layers`) checks the same of every file,
# headers that no file of their own layer compiles included.
# The oops_layer calls below are the one table of the layers and what each depends on;
# docs/architecture.md shows it, and scripts/check-docs.py checks that it agrees.
function(oops_layer layer)
  cmake_parse_arguments(L "" "" "SOURCES;DEPENDS" ${ARGN})
  set(visible ${layer})
  set(libraries "")
  foreach(d IN LISTS L_DEPENDS)
    list(APPEND visible ${OOPS_VISIBLE_${d}})
    list(APPEND libraries oops_${d})
  endforeach()
  list(REMOVE_DUPLICATES visible)
  set(OOPS_VISIBLE_${layer} ${visible} PARENT_SCOPE)
  set(root ${CMAKE_BINARY_DIR}/layers/${layer})
  file(MAKE_DIRECTORY ${root})
  file(GLOB present RELATIVE ${root} LIST_DIRECTORIES true ${root}/*)
  foreach(p IN LISTS present)
    if(NOT p IN_LIST visible)
      file(REMOVE ${root}/${p})
    endif()
  endforeach()
  foreach(v IN LISTS visible)
    if(NOT IS_SYMLINK ${root}/${v})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${v} ${root}/${v} SYMBOLIC)
    endif()
  endforeach()
  if(L_SOURCES)
    add_library(oops_${layer} STATIC ${L_SOURCES})
    # the Python module links the layers into a shared object
    set_target_properties(oops_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ${OOPS_PYTHON_PIC})
    target_include_directories(oops_${layer} PUBLIC ${root})
    target_link_libraries(oops_${layer} PUBLIC ${libraries})
  else()
    add_library(oops_${layer} INTERFACE)  # headers only
    target_include_directories(oops_${layer} INTERFACE ${root})
    target_link_libraries(oops_${layer} INTERFACE ${libraries})
  endif()
endfunction()

# src/core: Error, the value types, hashing (headers only)
oops_layer(core)
target_compile_definitions(oops_core INTERFACE OOPS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# src/lang: the instruction list, opcode layout, declarations, program text <-> tokens
oops_layer(lang SOURCES src/lang/language.cpp DEPENDS core)
# src/machine: tape, model, the interpreter loop and the domain interface it runs the goal test of
oops_layer(machine SOURCES src/machine/tape.cpp src/machine/model.cpp src/machine/interpreter.cpp
                           src/machine/domain.cpp
                   DEPENDS lang)
target_link_libraries(oops_machine PUBLIC nlohmann_json::nlohmann_json)
if(OOPS_SWITCH_DISPATCH)
  target_compile_definitions(oops_machine PUBLIC OOPS_SWITCH_DISPATCH)
endif()
# src/experiment: the experiment model (the search's input) and its TOML loader
oops_layer(experiment SOURCES src/experiment/experiment.cpp DEPENDS machine)
target_link_libraries(oops_experiment PRIVATE tomlplusplus::tomlplusplus)
# src/search: Try, the OOPS driver, the phase backends and the merge of a split phase
find_package(Threads REQUIRED)
oops_layer(search SOURCES src/search/search.cpp src/search/try.cpp src/search/threads.cpp
                          src/search/split.cpp src/search/job_queue.cpp src/search/job_walk.cpp
                          src/search/rank_loads.cpp src/search/virtual_clocks.cpp
                          src/search/wire.cpp src/search/mpi.cpp
                          src/search/merge.cpp src/search/memory.cpp src/search/scaling.cpp
                          src/search/root_ahead.cpp
                          ${CMAKE_BINARY_DIR}/generated/source_id.cpp
                   DEPENDS experiment)
target_link_libraries(oops_search PUBLIC Threads::Threads)
# the sources' own hash (the MPI ranks' build id, mpi.cpp), rewritten when any of them changes
file(GLOB_RECURSE OOPS_SOURCE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*
     ${PROJECT_SOURCE_DIR}/apps/*)
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/generated/source_id.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/source_id.cpp -P ${PROJECT_SOURCE_DIR}/cmake/source_id.cmake
  DEPENDS ${OOPS_SOURCE_FILES} ${PROJECT_SOURCE_DIR}/cmake/source_id.cmake
  COMMENT "Hashing the sources (the build id)")
# MPI (OpenMPI: libopenmpi-dev): `mpirun -n N oops run` searches each large phase on all ranks
# (src/search/mpi.cpp, docs/cluster.md). Optional: without it mpi.cpp is built without the
# backend, and oops under mpirun runs as N separate processes would.
set(OOPS_HAVE_MPI OFF)
if(OOPS_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, not the deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(OOPS_HAVE_MPI ON)
    target_link_libraries(oops_search PRIVATE MPI::MPI_CXX)
    target_compile_definitions(oops_search PRIVATE OOPS_HAVE_MPI)
    message(STATUS "oops: MPI backend on (MPI ${MPI_CXX_VERSION})")
  else()
    message(STATUS "oops: no MPI found: building without the MPI backend (docs/cluster.md)")
  endif()
else()
  message(STATUS "oops: OOPS_MPI=OFF: building without the MPI backend")
endif()
# src/render: a headless OpenGL context (EGL), images (PNG), videos (ffmpeg), and the interface a
# domain implements to draw its runs
oops_layer(render SOURCES src/render/gl_context.cpp src/render/image.cpp src/render/video.cpp
                          src/render/render.cpp
                  DEPENDS machine)
target_link_libraries(oops_render PRIVATE OpenGL::EGL PNG::PNG)
# src/domains: the plug-ins, each with its drawing, and the registry that lists them
oops_layer(domains SOURCES src/domains/registry.cpp src/domains/symmetry/symmetry.cpp
                           src/domains/hanoi/hanoi.cpp src/domains/snake/snake.cpp
                           src/domains/snake/world.cpp src/domains/snake/view.cpp
                           src/domains/snake/drawing.cpp src/domains/snake/mjcf_edit.cpp
                           src/domains/examples/examples.cpp
                           src/domains/examples/example_files.cpp
                   DEPENDS experiment render)
target_link_libraries(oops_domains PRIVATE mujoco::mujoco ZLIB::ZLIB tinyxml2::tinyxml2)
# The sources that compile the interpreter loop (machine/interpreter_loop.hpp: one function of a
# hundred cases). GCC allocates registers there region by region by default and spills values
# that every step uses; allocating the function as one region keeps more of them in registers:
# 4 % fewer machine instructions on hanoi-solver-20, 1 % on the symmetry workloads
# (docs/search.md, "Where the time goes").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/machine/interpreter.cpp src/domains/hanoi/hanoi.cpp
                              src/domains/symmetry/symmetry.cpp src/domains/examples/examples.cpp
                              PROPERTIES COMPILE_OPTIONS -fira-region=one)
endif()
# src/run: oops exec, run directories and checkpoints, plots, report, scorecard, bench, sweep,
# render
oops_layer(run SOURCES
           # the run and its directory: the run loop, checkpoint, summary, job log, their files
           src/run/rundir/run.cpp src/run/rundir/checkpoint.cpp src/run/rundir/summary.cpp
           src/run/rundir/job_log.cpp src/run/rundir/atomic_file.cpp src/run/rundir/scratch_dir.cpp
           src/run/rundir/json_text.cpp src/run/rundir/memory_budget.cpp src/run/rundir/text.cpp
           # what runs and experiments are read for: programs executed, runs replayed, scorecards
           src/run/analysis/exec.cpp src/run/analysis/replay.cpp src/run/analysis/scorecard.cpp
           # one file a command: what apps/oops/main.cpp dispatches to
           src/run/commands/exec.cpp src/run/commands/instructions.cpp src/run/commands/options.cpp
           src/run/commands/run.cpp
           src/run/commands/show.cpp src/run/commands/plot.cpp src/run/commands/report.cpp
           src/run/commands/render.cpp src/run/commands/bench.cpp src/run/commands/sweep.cpp
           src/run/commands/scaling.cpp
           DEPENDS search domains)

add_executable(oops apps/oops/main.cpp)
target_link_libraries(oops PRIVATE oops_run CLI11::CLI11)
set_target_properties(oops PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
# no file includes a header of a layer above its own (see oops_layer above)
add_test(NAME layers COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-layers.sh ${CMAKE_BINARY_DIR})
add_subdirectory(tests)
if(OOPS_BENCH)
  add_subdirectory(bench)
endif()
if(OOPS_PYTHON_PIC)
  add_subdirectory(python)
endif()
