find_package(PNG REQUIRED)
add_library(semcage_image image.cpp)
target_include_directories(semcage_image PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semcage_image PRIVATE PNG::PNG)
