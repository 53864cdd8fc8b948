# The main job: the paper's nexting experiment on the pen simulator or a real .crtrlog log.
# Its command line is parsed by CLI11 and its JSON files written by nlohmann-json (Debian's libcli11-dev and
# nlohmann-json3-dev, installed by scripts/bootstrap.sh); the library itself needs neither.
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
# The live view (--serve): cpp-httplib serves it (libcpp-httplib-dev), Chart.js draws it (libjs-chart.js).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(NEXTING_CHART_JS "/usr/share/javascript/chart.js/chart.min.js" CACHE FILEPATH "Chart.js, as Debian's libjs-chart.js installs it")
add_executable(critterbot_nexting main.cpp)
target_link_libraries(critterbot_nexting PRIVATE nexting::critterbot CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_definitions(critterbot_nexting PRIVATE NEXTING_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
                                                      NEXTING_CHART_JS="${NEXTING_CHART_JS}")
nexting_setup_target(critterbot_nexting)
# The figures of the evaluation are drawn by nexting.plot (python/nexting/plot.py: numpy and matplotlib only),
# which the program runs by its path at the end.
# NEXTING_PYTHON: the Python that runs it (make passes the build's virtual environment's).
set(NEXTING_PYTHON "python3" CACHE STRING "The Python (with numpy and matplotlib) that draws the main job's figures")
target_compile_definitions(critterbot_nexting PRIVATE NEXTING_FIGURES_SCRIPT="${PROJECT_SOURCE_DIR}/python/nexting/plot.py"
                                                      NEXTING_PYTHON="${NEXTING_PYTHON}")
# Built with MPI, the program also runs the wide Horde sharded over mpirun's ranks (--gvfs, sharded_job.hpp).
if(MPI_CXX_FOUND)
  target_link_libraries(critterbot_nexting PRIVATE MPI::MPI_CXX)
  target_compile_definitions(critterbot_nexting PRIVATE NEXTING_WITH_MPI=1)
endif()
