cmake_minimum_required(VERSION 3.18...3.28)
project(dwnb_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# `make sanitize` (docs/reliability.md, Sanitizers): every C++ file here and nanobind's
# own compiled with AddressSanitizer and UndefinedBehaviorSanitizer, into a separate build
# folder; Python loads the module with libasan preloaded. Off for every other build.
option(DWNB_SANITIZE "Build with -fsanitize=address,undefined (make sanitize)" OFF)
if(DWNB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# Debian: libcgal-dev 5.5, libeigen3-dev 3.4, libembree-dev 3.13 (+ libtbb-dev)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3.13 REQUIRED)

# One folder per concept (cpp/mesh, proximity, render, cloth); all of them compile into
# one static library, dwnb_cpp, with no Python in it. cpp/bindings links it into the module.
file(GLOB DWNB_MESH_SOURCES CONFIGURE_DEPENDS cpp/mesh/*.cpp)
file(GLOB DWNB_PROXIMITY_SOURCES CONFIGURE_DEPENDS cpp/proximity/*.cpp cpp/render/*.cpp)
file(GLOB DWNB_CLOTH_SOURCES CONFIGURE_DEPENDS cpp/cloth/*.cpp)
file(GLOB DWNB_BINDING_SOURCES CONFIGURE_DEPENDS cpp/bindings/*.cpp)

add_library(dwnb_cpp STATIC ${DWNB_MESH_SOURCES} ${DWNB_PROXIMITY_SOURCES} ${DWNB_CLOTH_SOURCES})
target_include_directories(dwnb_cpp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(dwnb_cpp PUBLIC CGAL::CGAL Eigen3::Eigen embree TBB::tbb)
target_compile_options(dwnb_cpp PRIVATE -O2)

# Optional: CHOLMOD (Debian libsuitesparse-dev) for the cloth solver's sparse Cholesky;
# without it the solver falls back to Eigen's SimplicialLDLT.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  message(STATUS "cloth: CHOLMOD found (${CHOLMOD_LIBRARY})")
  target_include_directories(dwnb_cpp PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(dwnb_cpp PRIVATE ${CHOLMOD_LIBRARY} ${CMAKE_DL_LIBS})
  target_compile_definitions(dwnb_cpp PRIVATE DWNB_HAVE_CHOLMOD=1)
else()
  message(STATUS "cloth: CHOLMOD not found, using Eigen's SimplicialLDLT")
endif()

nanobind_add_module(_core NB_STATIC NOMINSIZE ${DWNB_BINDING_SOURCES})
target_link_libraries(_core PRIVATE dwnb_cpp ${CMAKE_DL_LIBS})
# Built into <build>/dwnb/, the layout stubgen imports it from (as dwnb._core, below).
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dwnb)
install(TARGETS _core LIBRARY DESTINATION dwnb)
# The sanitized build stops here: it has no stubs (the plain Python that stubgen runs
# under cannot load an ASan module); `make sanitize` never installs it.
if(DWNB_SANITIZE)
  return()
endif()

# Type stubs of dwnb._core, generated from the built module at build time by nanobind's
# stubgen and installed next to it. Its submodules (cloth, cloth.testing) make them a
# stub package: dwnb/_core/__init__.pyi, dwnb/_core/cloth/__init__.pyi and
# dwnb/_core/cloth/testing.pyi (type checkers read dwnb/_core/ for the stubs; Python
# imports the extension module beside it). This is what
# nanobind_add_stub(RECURSIVE MODULE dwnb._core ...) runs, except that Python runs
# with -I -S: with site-packages, `import dwnb` finds an installed dwnb, or an editable
# install's source tree, before the build tree, so the stubs would describe the
# previously built module or fail to import it. stubgen and _core need only the
# standard library.
if(EXISTS "${NB_DIR}/src/stubgen.py")
  set(DWNB_STUBGEN "${NB_DIR}/src/stubgen.py")
else()
  set(DWNB_STUBGEN "${NB_DIR}/stubgen.py")
endif()
set(DWNB_STUB_DIR ${CMAKE_CURRENT_BINARY_DIR}/dwnb/_core)
set(DWNB_STUBS ${DWNB_STUB_DIR}/__init__.pyi ${DWNB_STUB_DIR}/cloth/__init__.pyi ${DWNB_STUB_DIR}/cloth/testing.pyi)
add_custom_command(
  OUTPUT ${DWNB_STUBS}
  COMMAND "${Python_EXECUTABLE}" -I -S "${DWNB_STUBGEN}" -q -r -i "${CMAKE_CURRENT_BINARY_DIR}" -m dwnb._core
          -O "${CMAKE_CURRENT_BINARY_DIR}/dwnb"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  DEPENDS _core "${DWNB_STUBGEN}"
  COMMENT "Generating the dwnb._core stubs")
add_custom_target(_core_stubs ALL DEPENDS ${DWNB_STUBS})
install(DIRECTORY ${DWNB_STUB_DIR} DESTINATION dwnb FILES_MATCHING PATTERN "*.pyi")
# An editable install (`make`) imports dwnb from the source tree, where the type checker
# also reads it: the stubs are copied there too (git ignores dwnb/_core/).
if(SKBUILD_STATE STREQUAL "editable")
  add_custom_command(TARGET _core_stubs POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${DWNB_STUB_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/dwnb/_core
    COMMENT "Copying the dwnb._core stubs into the source tree (editable install)")
endif()
