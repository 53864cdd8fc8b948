# The nexting._nexting extension module. Built by scikit-build-core from the top-level pyproject.toml
# (pip install .), which sets NEXTING_BUILD_PYTHON=ON; or in a CMake build tree for development.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG QUIET)
if(NOT pybind11_FOUND)
  # pip's pybind11 knows where its CMake files are.
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir OUTPUT_VARIABLE pybind11_DIR
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE pybind11_status)
  find_package(pybind11 2.12 CONFIG REQUIRED)
endif()

# python -m nexting runs the main job of apps/critterbot_nexting through the module (src/main_job.cpp): it
# links the critterbot_nexting_job library, with what that needs (CLI11, nlohmann-json, cpp-httplib), and
# the live view's page and Chart.js are read at run time from where they are at build time, or from the
# installed package's copies (below).
include("${PROJECT_SOURCE_DIR}/cmake/critterbot_nexting_job.cmake")
set(NEXTING_CHART_JS_LICENSE "/usr/share/doc/libjs-chart.js/copyright" CACHE FILEPATH "Chart.js's copyright and licence (MIT)")
set(main_job_dir "${PROJECT_SOURCE_DIR}/apps/critterbot_nexting")

# The longest to compile first, so that the two cores stay busy to the end.
pybind11_add_module(_nexting MODULE
  src/pipeline.cpp src/learn.cpp src/pipeline_more.cpp src/learn_more.cpp src/eval.cpp src/horde.cpp
  src/critterbot.cpp src/features.cpp src/live.cpp src/module.cpp src/main_job.cpp)
target_link_libraries(_nexting PRIVATE critterbot_nexting_job)
nexting_setup_target(_nexting)
# pybind11 code is full of intentional shadowing and unused-parameter patterns in lambdas; keep -Wall.
target_compile_options(_nexting PRIVATE -Wno-pedantic)

if(SKBUILD)
  install(TARGETS _nexting LIBRARY DESTINATION nexting)
  # The live view's page and Chart.js (with its licence) go into the package, so that python -m nexting
  # --serve works where neither the source tree nor libjs-chart.js is.
  install(FILES "${main_job_dir}/web/index.html" DESTINATION nexting/web)
  if(EXISTS "${NEXTING_CHART_JS}")
    install(FILES "${NEXTING_CHART_JS}" DESTINATION nexting/web RENAME chart.min.js)
    if(EXISTS "${NEXTING_CHART_JS_LICENSE}")
      install(FILES "${NEXTING_CHART_JS_LICENSE}" DESTINATION nexting/web RENAME chart.js.copyright)
    endif()
  else()
    message(WARNING "Chart.js is not at ${NEXTING_CHART_JS}: the package's --serve will not find it")
  endif()
else()
  # In a build tree: the package next to the module, so PYTHONPATH=<build>/python/site works.
  set(site "${CMAKE_CURRENT_BINARY_DIR}/site/nexting")
  set_target_properties(_nexting PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${site}")
  file(GLOB package_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/nexting/*.py" "${CMAKE_CURRENT_SOURCE_DIR}/nexting/*.pyi"
       "${CMAKE_CURRENT_SOURCE_DIR}/nexting/py.typed")
  file(GLOB module_stubs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/nexting/_nexting/*.pyi")
  # Copied whenever one of them changes, not only when the module is linked again: a change of a .py file
  # alone reaches the tests.
  set(site_stamp "${CMAKE_CURRENT_BINARY_DIR}/site.stamp")
  add_custom_command(OUTPUT "${site_stamp}"
                     COMMAND ${CMAKE_COMMAND} -E make_directory "${site}/_nexting"
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_files} "${site}"
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${module_stubs} "${site}/_nexting"
                     COMMAND ${CMAKE_COMMAND} -E touch "${site_stamp}"
                     DEPENDS ${package_files} ${module_stubs}
                     COMMENT "Copying the Python package beside the module")
  add_custom_target(nexting_python_package ALL DEPENDS "${site_stamp}")
endif()
