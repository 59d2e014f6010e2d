cmake_minimum_required(VERSION 3.18...3.28)
project(dwnb_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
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

# One folder per concept; each compiles into a static library with no Python in it.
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
target_link_libraries(_core PRIVATE dwnb_cpp)
install(TARGETS _core LIBRARY DESTINATION dwnb)
