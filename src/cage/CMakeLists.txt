# semcage_cage: automatic cages (alpha wrap + guarded Garland-Heckbert simplification) with CGAL.
# Optional: without CGAL (Debian: libcgal-dev) it is skipped with a message and everything else
# builds as before. auto_cage.cpp is the only translation unit that includes CGAL.
find_package(CGAL QUIET)
if(NOT CGAL_FOUND)
  message(STATUS "semcage_cage (automatic cages, `semcage cage`) skipped: CGAL not found. Install libcgal-dev to build it.")
  return()
endif()
# Garland-Heckbert policies need CGAL's Eigen support.
include(CGAL_Eigen3_support)
if(NOT TARGET CGAL::Eigen3_support)
  message(STATUS "semcage_cage skipped: CGAL::Eigen3_support is not available (CGAL ${CGAL_VERSION} without Eigen 3)")
  return()
endif()
message(STATUS "semcage_cage: CGAL ${CGAL_VERSION}")

add_library(semcage_cage auto_cage.cpp)
target_include_directories(semcage_cage PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semcage_cage PUBLIC semcage_core PRIVATE CGAL::CGAL CGAL::Eigen3_support)
