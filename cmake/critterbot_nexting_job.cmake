# The main job (apps/critterbot_nexting/job.cpp: main_job() with run<float> and run<double>), most of the
# program's code, compiled once as an OBJECT library that both the critterbot_nexting program and the
# Python module (python -m nexting) link: under the sanitizers it takes four minutes, which each of them
# used to spend on its own copy. Included by apps/critterbot_nexting and python/; whichever comes first
# defines it.
include_guard(GLOBAL)

find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
# The live view (--serve): cpp-httplib serves it (libcpp-httplib-dev), Chart.js draws it (libjs-chart.js).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(NEXTING_CHART_JS "/usr/share/javascript/chart.js/chart.min.js" CACHE FILEPATH "Chart.js, as Debian's libjs-chart.js installs it")

set(_job_dir "${PROJECT_SOURCE_DIR}/apps/critterbot_nexting")
add_library(critterbot_nexting_job OBJECT "${_job_dir}/job.cpp")
target_include_directories(critterbot_nexting_job PUBLIC "${_job_dir}")
target_link_libraries(critterbot_nexting_job PUBLIC nexting::critterbot CLI11::CLI11 nlohmann_json::nlohmann_json
                                                    PkgConfig::HTTPLIB)
# Where the live view's page and Chart.js are read from by default (the Python package passes its own).
target_compile_definitions(critterbot_nexting_job PUBLIC NEXTING_WEB_DIR="${_job_dir}/web"
                                                         NEXTING_CHART_JS="${NEXTING_CHART_JS}")
# Position-independent and hidden, as the Python module's own code is.
set_target_properties(critterbot_nexting_job PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                        VISIBILITY_INLINES_HIDDEN ON)
nexting_setup_target(critterbot_nexting_job)
