// normpack's version.
#pragma once

#define NORMPACK_VERSION_MAJOR 0
#define NORMPACK_VERSION_MINOR 4
#define NORMPACK_VERSION_PATCH 8
#define NORMPACK_VERSION_STRING "0.4.8"
