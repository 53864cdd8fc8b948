#pragma once
// Version of the nexting library. CMake reads these three lines to set the project version.
#define NEXTING_VERSION_MAJOR 0
#define NEXTING_VERSION_MINOR 1
#define NEXTING_VERSION_PATCH 0

#define NEXTING_VERSION_STRING "0.1.0"
