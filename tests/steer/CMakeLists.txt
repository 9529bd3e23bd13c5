target_sources(gto_tests PRIVATE dubins_space_test.cpp batch_steer_test.cpp optimized_adapter_test.cpp
                                 planner_test.cpp)
# dubins_space_test compares with OMPL's DubinsStateSpace through tests/models' child-process
# reference (ompl_reference.cpp, already in gto_tests).
target_link_libraries(gto_tests PRIVATE gputrajopt::steer gto::ompl)
