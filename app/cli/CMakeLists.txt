# imutester-cli: one source file per subcommand (*Command.cpp), each registering itself.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(imutester-cli ${_sources})
target_link_libraries(imutester-cli PRIVATE imutester_core imutester_warnings Threads::Threads)
target_include_directories(imutester-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
