# The main job: the paper's nexting experiment on the pen simulator or a real .crtrlog log.
add_executable(critterbot_nexting main.cpp)
target_link_libraries(critterbot_nexting PRIVATE nexting::nexting)
nexting_setup_target(critterbot_nexting)
# The figures of the evaluation are drawn by figures.py (matplotlib), which the program calls at the end.
target_compile_definitions(critterbot_nexting PRIVATE NEXTING_FIGURES_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/figures.py")
