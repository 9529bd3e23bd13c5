# Debian's OMPL config has no imported target and its OMPL_LIBRARIES names unversioned Boost
# .so files that libompl-dev does not pull in. Wrap libompl.so alone (it carries its Boost
# dependencies) in an imported target; imported include directories are -isystem, which keeps
# OMPL's own warnings out of our -Werror builds. Only ompl-1.5 is added: putting /usr/include
# on the system path would break libstdc++'s #include_next.
find_package(ompl REQUIRED)
find_library(GTO_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
add_library(gto::ompl UNKNOWN IMPORTED)
set_target_properties(gto::ompl PROPERTIES
  IMPORTED_LOCATION "${GTO_OMPL_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}")
target_link_libraries(gto::ompl INTERFACE Eigen3::Eigen)
message(STATUS "gputrajopt: OMPL ${OMPL_VERSION} (${GTO_OMPL_LIBRARY})")
