find_package(CLI11 REQUIRED)
add_executable(semcage-voice main.cpp)
target_link_libraries(semcage-voice PRIVATE semcage_voice semcage_io semcage_core CLI11::CLI11)
install(TARGETS semcage-voice)
