# The main job: the paper's nexting experiment on the pen simulator or a real .crtrlog log.
add_executable(critterbot_nexting main.cpp)
target_link_libraries(critterbot_nexting PRIVATE nexting::nexting)
nexting_setup_target(critterbot_nexting)
