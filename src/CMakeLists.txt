# One static library per concept (DESIGN.md §1); sources are globbed so a new file in a module
# folder is picked up without editing this list.
# A module folder that has only headers becomes an INTERFACE library.
function(illum_module name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(_srcs)
    add_library(${name} STATIC ${_srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  endif()
endfunction()

function(illum_link name)
  get_target_property(_type ${name} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(${name} PUBLIC ${ARGN})
  endif()
endfunction()

# Start-up (issue #7): the illum executable links neither OpenImageIO nor OpenColorIO (whose
# Debian builds pull in ~250 libraries: --help took 0.2-0.4 s and 134 MiB with them). Everything that needs them is
# built into the imaging module, libillum_imaging.so, which the executable dlopen()s when a
# texture, a non-EXR image, a preview or the OCIO config is needed (src/imaging/imaging_api.h).
# Libraries marked "module" below are linked only into the module (and into tests); they are
# position-independent for that. Test executables may link OIIO directly.
include(GNUInstallDirs)
set(ILLUM_IMAGING_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/illum)
# Where the module is, relative to the executable's directory; the build tree uses the same
# layout (build/bin/illum, build/<libdir>/illum/libillum_imaging.so) as an installation.
file(RELATIVE_PATH ILLUM_IMAGING_RELATIVE_DIR ${CMAKE_INSTALL_FULL_BINDIR}
  ${CMAKE_INSTALL_FULL_LIBDIR}/illum)

# Position-independent for the module; hidden visibility so that -fPIC code may still inline
# and bind its own functions directly (nothing here is exported from the module or the
# executable anyway).
function(illum_pic name)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
function(illum_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  illum_pic(${name})
endfunction()

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
  ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
illum_module(illum_core core)
target_include_directories(illum_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
illum_link(illum_core fmt::fmt TBB::tbb Threads::Threads)
target_include_directories(illum_core PUBLIC ${FAST_FLOAT_INCLUDE_DIR})
illum_pic(illum_core)

add_library(illum_shaders INTERFACE)
target_include_directories(illum_shaders INTERFACE ${PROJECT_SOURCE_DIR}/shaders ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(illum_shaders INTERFACE illum_core)

illum_module(illum_scene scene)
illum_link(illum_scene illum_core tomlplusplus::tomlplusplus)

# color: which config file (no OCIO; executable and module) and the OCIO side (module).
illum_library(illum_color_file color/config_file.cpp)
target_link_libraries(illum_color_file PUBLIC illum_core)
target_compile_definitions(illum_color_file PRIVATE
  ILLUM_SOURCE_OCIO_CONFIG="${PROJECT_SOURCE_DIR}/config/ocio/config.ocio")
illum_library(illum_color color/ocio_config.cpp)  # module
target_link_libraries(illum_color PUBLIC illum_color_file PkgConfig::OCIO)

# film: EXR (OpenEXR; executable and module), previews (OIIO + OCIO; module).
illum_library(illum_film film/film.cpp film/exr_io.cpp film/atomic_file.cpp film/compare.cpp
  film/checkpoint.cpp film/channel_image.cpp film/flip.cpp film/magma.cpp film/significance.cpp
  film/statistical_test.cpp film/image_comparison.cpp film/comparison_report.cpp film/exr_parts.cpp)
target_link_libraries(illum_film PUBLIC illum_core OpenEXR::OpenEXR Imath::Imath)
illum_library(illum_preview film/preview.cpp)  # module
target_link_libraries(illum_preview PUBLIC illum_film illum_color PkgConfig::OIIO)

illum_module(illum_texture texture)  # module
illum_link(illum_texture illum_core illum_color illum_shaders PkgConfig::OIIO)
illum_pic(illum_texture)
if(ILLUM_SANITIZE)
  # OIIO 2.4's TextureSystem::destroy bug (tools/sanitizers/asan.supp, src/texture/textures.cpp).
  target_compile_definitions(illum_texture PRIVATE ILLUM_SANITIZED=1)
endif()

# The imaging module and the executable's loader for it.
add_library(illum_imaging MODULE ${CMAKE_CURRENT_SOURCE_DIR}/imaging/module/imaging_module.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/imaging/module/live_server.cpp)
target_link_libraries(illum_imaging PRIVATE illum_texture illum_preview illum_shaders
  PkgConfig::HTTPLIB)
set_target_properties(illum_imaging PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${ILLUM_IMAGING_MODULE_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/imaging/module/imaging_module.map)
target_link_options(illum_imaging PRIVATE -Wl,--as-needed
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/imaging/module/imaging_module.map)
# Every symbol resolved at link time, except in sanitizer builds: clang links the sanitizer
# runtime into executables only, and the module finds it there when loaded.
if(NOT ILLUM_SANITIZE)
  target_link_options(illum_imaging PRIVATE -Wl,-z,defs)
endif()

illum_module(illum_imaging_client imaging)
illum_link(illum_imaging_client illum_core illum_film illum_color_file illum_scene illum_shaders
  ${CMAKE_DL_LIBS})
target_compile_definitions(illum_imaging_client PRIVATE
  ILLUM_IMAGING_RELATIVE_PATH="${ILLUM_IMAGING_RELATIVE_DIR}/libillum_imaging.so"
  ILLUM_IMAGING_BUILD_PATH="$<TARGET_FILE:illum_imaging>")

illum_module(illum_accel accel)
illum_link(illum_accel illum_core illum_scene embree)

illum_module(illum_lights lights)
illum_link(illum_lights illum_core illum_scene illum_shaders illum_film illum_imaging_client)

illum_module(illum_integrators integrators)
illum_link(illum_integrators illum_core illum_scene illum_accel illum_lights illum_imaging_client
  illum_shaders illum_film)

# lookdev: the shader ball stage, studio environment, sweeps and contact sheets (issue #10).
illum_module(illum_lookdev lookdev)
illum_link(illum_lookdev illum_integrators illum_lights illum_film illum_imaging_client illum_scene)

illum_module(illum_app_lib app)
illum_link(illum_app_lib illum_integrators illum_lookdev illum_film illum_imaging_client illum_scene
  CLI11::CLI11)


add_executable(illum ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(illum PRIVATE illum_app_lib)
# --as-needed: no DT_NEEDED for a library nothing in the executable uses.
target_link_options(illum PRIVATE -Wl,--as-needed)
set_target_properties(illum PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(illum illum_imaging)  # building illum builds what it loads

install(TARGETS illum RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS illum_imaging LIBRARY DESTINATION ${ILLUM_IMAGING_MODULE_DIR})
# The OCIO config the binary looks for at <prefix>/share/illum/ocio/config.ocio.
install(FILES ${PROJECT_SOURCE_DIR}/config/ocio/config.ocio
  DESTINATION ${CMAKE_INSTALL_DATADIR}/illum/ocio)
# The SIMD kernel's lane-wise square roots vectorise only without errno (sqrt is exact either
# way, so the images do not change).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/integrators/diffuse_kernel.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
