# Applications built on the library: programs with a command line and files of their own, not examples.
add_subdirectory(critterbot_nexting)
add_subdirectory(pen_server)
