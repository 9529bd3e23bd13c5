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

# ---- Fused multiply-add on the host ------------------------------------------------------------
# The solver's products and eliminations are written with gto::fmadd (linalg/scalar_math.h):
# an exact fused multiply-add on both sides, so the CPU backends and the kernel (built without
# nvcc's own contraction, cuda/CMakeLists.txt) do the same arithmetic and take the same branches.
# -ffp-contract=off keeps GCC from fusing anything else; -mfma makes each fmadd one instruction
# instead of a call to libm's fma (the same bits, far slower). AUTO: -mfma where the compiler
# takes it and the build machine's CPU has FMA; the binaries then need such a CPU.
set(GTO_HOST_FMA AUTO CACHE STRING "Host FMA instructions (-mfma): AUTO (if this CPU has them), ON, OFF")
set_property(CACHE GTO_HOST_FMA PROPERTY STRINGS AUTO ON OFF)
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
set(GTO_USE_HOST_FMA OFF)
if(GTO_HOST_FMA STREQUAL "ON")
  set(GTO_USE_HOST_FMA ON)
elseif(GTO_HOST_FMA STREQUAL "AUTO")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS -mfma)
  check_cxx_source_runs([=[
    int main() { __builtin_cpu_init(); return __builtin_cpu_supports("fma") ? 0 : 1; }
  ]=] GTO_CPU_HAS_FMA)
  unset(CMAKE_REQUIRED_FLAGS)
  if(GTO_CPU_HAS_FMA)
    set(GTO_USE_HOST_FMA ON)
  endif()
endif()
if(GTO_USE_HOST_FMA)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-mfma>)
endif()
message(STATUS "gputrajopt: host FMA instructions ${GTO_USE_HOST_FMA} (GTO_HOST_FMA=${GTO_HOST_FMA})")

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
