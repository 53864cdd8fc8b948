# The main job: the paper's nexting experiment on the pen simulator or a real .crtrlog log.
# Its command line is parsed by CLI11 and its JSON files written by nlohmann-json (Debian's libcli11-dev and
# nlohmann-json3-dev, installed by scripts/bootstrap.sh); the library itself needs neither.
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
add_executable(critterbot_nexting main.cpp)
target_link_libraries(critterbot_nexting PRIVATE nexting::critterbot CLI11::CLI11 nlohmann_json::nlohmann_json)
nexting_setup_target(critterbot_nexting)
# The figures of the evaluation are drawn by figures.py (matplotlib), which the program calls at the end.
target_compile_definitions(critterbot_nexting PRIVATE NEXTING_FIGURES_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/figures.py")
