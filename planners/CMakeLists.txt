# The batch planners (planners/): OMPL planners whose edges are BatchSteer's optimized,
# certified trajectories, solved a round at a time. One of the places OMPL headers may
# appear (DESIGN.md). Headers are included as "planners/<name>.h", from the project root.
add_library(gputrajopt_planners batch_prm.cpp batch_rrtstar.cpp planner_common.cpp)
add_library(gputrajopt::planners ALIAS gputrajopt_planners)
target_include_directories(gputrajopt_planners PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gputrajopt_planners PUBLIC gputrajopt_steer PRIVATE $<BUILD_INTERFACE:gto_warnings>)
# Not installed or exported: it builds on gputrajopt_steer, which is not exported yet (see
# src/steer/CMakeLists.txt); export both together, with their headers, once that one is.
