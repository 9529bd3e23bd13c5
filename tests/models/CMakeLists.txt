target_sources(gto_tests PRIVATE dubins_path_test.cpp ompl_reference.cpp)
# OMPL serves only as an independent reference here (run in a child process: it can abort).
target_link_libraries(gto_tests PRIVATE gto::ompl)
