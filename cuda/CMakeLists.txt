# CUDA code: the ordered 3x3 matrix-product reduction (bench_matreduce) and the Dubins
# solver kernel with its backend. Only sources in this folder include CUDA runtime headers;
# matreduce.h and cuda_backend.h are plain C++.
add_library(gputrajopt_cuda STATIC matreduce.cu dubins_kernel.cu cuda_backend.cpp clearance_kernel.cu cuda_clearance.cpp)
add_library(gputrajopt::cuda ALIAS gputrajopt_cuda)
set_target_properties(gputrajopt_cuda PROPERTIES EXPORT_NAME cuda)  # gputrajopt::cuda when installed too
# Users write #include "cuda/matreduce.h", in the tree and after install alike.
target_include_directories(gputrajopt_cuda PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/gputrajopt>)
# cudart is PUBLIC: the backend's users link the runtime the library calls.
target_link_libraries(gputrajopt_cuda
  PUBLIC gputrajopt CUDA::cudart_static
  PRIVATE $<BUILD_INTERFACE:gto_warnings> $<BUILD_INTERFACE:Eigen3::Eigen>)
# No FMA contraction in the solver kernel: nvcc would fuse a * b + c wherever it likes, the CPU
# backends (-ffp-contract=off) never, and the two would take different branches (measured with
# contraction: a few edges per hundred took another path). The solver's fused multiply-adds
# are written out instead (gto::fmadd: products, dots, LU updates), exact on both sides, so the kernel
# still gets FFMA there and its statuses stay the CPU's, costs far inside 1e-9.
# -lineinfo: source-level profiles (Nsight Compute) without changing the code generated.
set_source_files_properties(dubins_kernel.cu PROPERTIES COMPILE_OPTIONS "-fmad=false;-lineinfo")
# The clearance kernel likewise: its bounds equal the host check's bit for bit.
set_source_files_properties(clearance_kernel.cu PROPERTIES COMPILE_OPTIONS "-fmad=false;-lineinfo")
# A profiling build (off by default): the solver kernel charges each block's clock cycles to
# the source line of each phase (block_exec_cuda.cuh); GTO_PHASE_PROFILE_OUT=FILE names the
# dump, scripts/phase_profile.py reads it. The kernel's registers change: no timing runs.
option(GTO_PHASE_PROFILE "Per-phase clock profile of the solver kernel (slower; profiling only)" OFF)
if(GTO_PHASE_PROFILE)
  target_compile_definitions(gputrajopt_cuda PRIVATE GTO_PHASE_PROFILE=1)
endif()
# Tools that link the library can offer the "cuda" backend.
target_compile_definitions(gputrajopt_cuda INTERFACE GTO_HAVE_CUDA_BACKEND=1)
# Eigen::Matrix3f in device code (the Eigen reduction variant) needs relaxed constexpr; #20012
# is Eigen's own (__host__ __device__ on defaulted functions).
target_compile_options(gputrajopt_cuda PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -diag-suppress=20012>)
install(TARGETS gputrajopt_cuda EXPORT gputrajoptTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES matreduce.h cuda_backend.h cuda_clearance.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gputrajopt/cuda)
