# The steering layer (include/gto/steer): BatchSteer, the Dubins state spaces and the adapter
# for stock OMPL planners. One of the three places OMPL headers may appear (DESIGN.md).
# Added from the top-level CMakeLists.txt after cuda/, so that "auto" can link the CUDA backend.
add_library(gputrajopt_steer batch_steer.cpp dubins_space.cpp optimized_adapter.cpp)
add_library(gputrajopt::steer ALIAS gputrajopt_steer)
target_link_libraries(gputrajopt_steer PUBLIC gputrajopt gto::ompl PRIVATE $<BUILD_INTERFACE:gto_warnings>)
if(GTO_HAVE_CUDA)
  # PUBLIC: its GTO_HAVE_CUDA_BACKEND definition tells batch_steer.cpp (and users) that
  # "cuda" exists, and the static CUDA backend's objects must reach the final link.
  target_link_libraries(gputrajopt_steer PUBLIC gputrajopt::cuda)
endif()
# Not installed or exported yet: gto::ompl is a build-tree imported target that the package
# config does not recreate, and tests/install's consumer checks the core library only. Export
# it together with an OMPL lookup in gputrajoptConfig.cmake and a consumer check.
