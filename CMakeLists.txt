cmake_minimum_required(VERSION 3.25)

# CUDA architectures must be known before project()/enable_language(CUDA), or nvcc builds sm_75.
if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
  set(CMAKE_CUDA_ARCHITECTURES 90 CACHE STRING "CUDA architectures (default: 90, H100/H200)")
endif()

project(gputrajopt VERSION 0.1.0 DESCRIPTION "Batched GPU trajectory optimization as an OMPL steering function"
        LANGUAGES CXX)

set(GTO_CUDA AUTO CACHE STRING "Build the CUDA parts: AUTO (if nvcc is found), ON (required), OFF")
set_property(CACHE GTO_CUDA PROPERTY STRINGS AUTO ON OFF)
option(GTO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GTO_BUILD_DEMOS "Build demos and benchmarks" ON)
option(GTO_WERROR "Treat warnings in our own code as errors" OFF)
option(GTO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (CPU parts)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CUDA_STANDARD 17)
set(CMAKE_CUDA_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- CUDA: optional --------------------------------------------------------------------------
set(GTO_HAVE_CUDA OFF)
if(NOT GTO_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(GTO_HAVE_CUDA ON)
  elseif(GTO_CUDA STREQUAL "ON")
    message(FATAL_ERROR "GTO_CUDA=ON but no CUDA compiler (nvcc) was found")
  endif()
endif()
if(GTO_HAVE_CUDA)
  message(STATUS "gputrajopt: CUDA ${CUDAToolkit_VERSION}, architectures ${CMAKE_CUDA_ARCHITECTURES}")
else()
  message(STATUS "gputrajopt: building without CUDA (GTO_CUDA=${GTO_CUDA}); the CUDA backend and GPU benchmarks are skipped")
endif()

# ---- Warnings and sanitizers for our own targets ----------------------------------------------
add_library(gto_warnings INTERFACE)
target_compile_options(gto_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow>
  $<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-Wall,-Wextra>)
if(GTO_WERROR)
  target_compile_options(gto_warnings INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Werror>
    $<$<COMPILE_LANGUAGE:CUDA>:-Werror=all-warnings -Xcompiler=-Werror>)
endif()
if(GTO_SANITIZE)
  if(GTO_HAVE_CUDA)
    message(FATAL_ERROR "GTO_SANITIZE=ON needs GTO_CUDA=OFF (sanitizers cover the CPU parts)")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(cmake/ompl_target.cmake)
include(cmake/ipopt.cmake)

# ---- The library ------------------------------------------------------------------------------
add_subdirectory(src)
if(GTO_HAVE_CUDA)
  add_subdirectory(cuda)
endif()
add_subdirectory(src/steer)  # after cuda/: the steering layer links the CUDA backend when built
add_subdirectory(planners)
if(GTO_BUILD_DEMOS)
  add_subdirectory(demos)
endif()
if(GTO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- Install and package config --------------------------------------------------------------
install(DIRECTORY include/gto DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gputrajoptTargets NAMESPACE gputrajopt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gputrajopt)
configure_package_config_file(cmake/gputrajoptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gputrajoptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gputrajopt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gputrajoptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gputrajoptConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gputrajoptConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gputrajopt)
