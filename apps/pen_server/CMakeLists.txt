# The pen simulator served as a Critterbot over the Disco protocol (docs/live.md); its command line by CLI11.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_executable(pen_server main.cpp)
target_link_libraries(pen_server PRIVATE nexting::critterbot CLI11::CLI11)
nexting_setup_target(pen_server)
