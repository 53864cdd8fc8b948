# The main job: the paper's nexting experiment on the pen simulator or a real .crtrlog log.
# Its command line is parsed by CLI11 and its JSON files written by nlohmann-json (Debian's libcli11-dev and
# nlohmann-json3-dev, installed by scripts/bootstrap.sh), its live view served by cpp-httplib; the library
# itself needs none of them. Its code is the critterbot_nexting_job library.
include("${PROJECT_SOURCE_DIR}/cmake/critterbot_nexting_job.cmake")
add_executable(critterbot_nexting main.cpp)
target_link_libraries(critterbot_nexting PRIVATE critterbot_nexting_job)
nexting_setup_target(critterbot_nexting)
# The figures of the evaluation are drawn by nexting.plot (python/nexting/plot.py: numpy and matplotlib only),
# which the program runs by its path at the end.
# NEXTING_PYTHON: the Python that runs it (make passes the build's virtual environment's).
set(NEXTING_PYTHON "python3" CACHE STRING "The Python (with numpy and matplotlib) that draws the main job's figures")
target_compile_definitions(critterbot_nexting PRIVATE NEXTING_FIGURES_SCRIPT="${PROJECT_SOURCE_DIR}/python/nexting/plot.py"
                                                      NEXTING_PYTHON="${NEXTING_PYTHON}")
# Built with MPI, the program also runs the wide Horde sharded over mpirun's ranks (--gvfs, sharded.cpp).
if(MPI_CXX_FOUND)
  target_sources(critterbot_nexting PRIVATE sharded.cpp)
  target_link_libraries(critterbot_nexting PRIVATE MPI::MPI_CXX)
  target_compile_definitions(critterbot_nexting PRIVATE NEXTING_WITH_MPI=1)
endif()
