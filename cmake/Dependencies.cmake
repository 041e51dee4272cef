# Debian 12 packaging traps (DESIGN.md §2): OpenColorIO's CMake package lives in /usr/share/cmake
# and OpenImageIO's names a missing /usr/include/opencv4, so both come from pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# illum lookdev --serve's HTTP server, in the imaging module only (src/imaging/imaging_api.h).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# PNG previews and label text, in the display module only (src/imaging/display_api.h).
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# (zlib: image_check.cpp inflates a PNG's image data before OpenImageIO decodes it.)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
find_package(embree 3.13 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(Imath 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
find_package(Threads REQUIRED)
