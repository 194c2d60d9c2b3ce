# The command-line options every front end loads a project with (semcage, semcage-editor,
# semcage-vr), declared once: included as "common/load_options.h".
find_package(CLI11 REQUIRED)
add_library(semcage_app_options STATIC load_options.cpp)
target_include_directories(semcage_app_options PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(semcage_app_options PUBLIC semcage_io CLI11::CLI11)
