find_package(CLI11 REQUIRED)
add_executable(semcage main.cpp)
target_link_libraries(semcage PRIVATE semcage_io semcage_core CLI11::CLI11)
