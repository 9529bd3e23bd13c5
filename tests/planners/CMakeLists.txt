target_sources(gto_tests PRIVATE planners_test.cpp)
target_link_libraries(gto_tests PRIVATE gputrajopt::planners)
