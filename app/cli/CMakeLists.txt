# imutester-cli: one source file per subcommand (*Command.cpp), each registering itself.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(imutester-cli ${_sources})
target_link_libraries(imutester-cli PRIVATE imutester_core imutester_warnings Threads::Threads)
target_include_directories(imutester-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
# Where `report --spec NAME` finds the shipped specifications (specs/): installed, else here.
include(GNUInstallDirs)
target_compile_definitions(imutester-cli PRIVATE
  IMUTESTER_INSTALLED_SPECS="${CMAKE_INSTALL_FULL_DATADIR}/imutester/specs"
  IMUTESTER_SOURCE_SPECS="${PROJECT_SOURCE_DIR}/specs")
