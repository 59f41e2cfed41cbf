cmake_minimum_required(VERSION 3.18)

# scikit-build-core passes the name and version from pyproject.toml; a plain CMake build
# (C++ tests, benchmarks, sanitizers) uses the same values.
if(NOT DEFINED SKBUILD_PROJECT_NAME)
  set(SKBUILD_PROJECT_NAME violinhand)
  set(SKBUILD_PROJECT_VERSION 0.1.0)
endif()
project(${SKBUILD_PROJECT_NAME} VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VIOLINHAND_BUILD_PYTHON "Build the Python module violinhand._core" ${SKBUILD})
option(VIOLINHAND_BUILD_TESTS "Build the C++ tests (GoogleTest, ctest)" OFF)
option(VIOLINHAND_BUILD_BENCH "Build the micro-benchmark binary violinhand_bench" OFF)
option(VIOLINHAND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(VIOLINHAND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
# Ceres is needed twice: its header-only automatic differentiation (ceres::Jet) in the core,
# and its compiled solvers as an independent reference in the tests. The Debian library is a
# non-PIC static archive, so only the tests link it.
find_package(Ceres CONFIG REQUIRED)
get_target_property(CERES_INCLUDE_DIRS Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)

file(GLOB VIOLINHAND_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(violinhand_core STATIC ${VIOLINHAND_CORE_SOURCES})
target_include_directories(violinhand_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_include_directories(violinhand_core SYSTEM PUBLIC ${CERES_INCLUDE_DIRS})
target_link_libraries(violinhand_core PUBLIC glm::glm Eigen3::Eigen)
target_compile_definitions(violinhand_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
target_compile_options(violinhand_core PRIVATE -Wall -Wextra -Wpedantic)

if(VIOLINHAND_BUILD_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB VIOLINHAND_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${VIOLINHAND_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE violinhand_core)
  target_compile_definitions(_core PRIVATE VIOLINHAND_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core DESTINATION violinhand)
endif()

if(VIOLINHAND_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
  file(GLOB VIOLINHAND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/tests/*_test.cpp)
  add_executable(violinhand_tests ${VIOLINHAND_TEST_SOURCES})
  target_include_directories(violinhand_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  target_link_libraries(violinhand_tests PRIVATE violinhand_core Ceres::ceres GTest::gtest_main)
  gtest_discover_tests(violinhand_tests DISCOVERY_TIMEOUT 60)
endif()

file(GLOB VIOLINHAND_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(VIOLINHAND_BUILD_BENCH AND VIOLINHAND_BENCH_SOURCES)
  find_package(benchmark CONFIG REQUIRED)
  add_executable(violinhand_bench ${VIOLINHAND_BENCH_SOURCES})
  target_link_libraries(violinhand_bench PRIVATE violinhand_core benchmark::benchmark)
endif()
