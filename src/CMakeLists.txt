# One static library per module (DESIGN.md §1), its sources listed. Headers are included by
# module: "core/math.h", "scene/obj_parser.h" from src/, "mtl/illum_table.h", "lobes/bsdf.h",
# "common/fresnel.h" from shaders/. Those two folders are the only include paths (never the
# project root), so each header has one spelling. Compiler warnings come from illum_warnings.
function(illum_module name)
  list(TRANSFORM ARGN PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE illum_warnings)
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
  illum_module(${name} ${ARGN})
  illum_pic(${name})
endfunction()

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
  ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
illum_library(illum_core core/diagnostics.cpp core/json.cpp core/mapped_file.cpp core/sampler.cpp
  core/temp_files.cpp)
target_include_directories(illum_core PUBLIC ${PROJECT_BINARY_DIR}/generated
  ${FAST_FLOAT_INCLUDE_DIR})
target_link_libraries(illum_core PUBLIC fmt::fmt TBB::tbb Threads::Threads)

# shaders/ is header-only: lobes and the MTL interpretation, on src/core maths only. Their
# energy-compensation tables (common/energy_tables.h) are computed when illum is built, by
# running the quadrature once (src/tables/make_energy_tables.cpp), and linked in as constants.
add_library(illum_shaders INTERFACE)
target_include_directories(illum_shaders INTERFACE ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(illum_shaders INTERFACE illum_core)
add_executable(illum_make_energy_tables ${CMAKE_CURRENT_SOURCE_DIR}/tables/make_energy_tables.cpp)
# (the shaders' include path without illum_shaders itself, which links the tables it makes)
target_include_directories(illum_make_energy_tables PRIVATE ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(illum_make_energy_tables PRIVATE illum_core illum_warnings)
set(ILLUM_ENERGY_TABLES ${PROJECT_BINARY_DIR}/generated/tables/energy_tables.cpp)
add_custom_command(OUTPUT ${ILLUM_ENERGY_TABLES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/generated/tables
  COMMAND illum_make_energy_tables ${ILLUM_ENERGY_TABLES}
  DEPENDS illum_make_energy_tables
  COMMENT "Computing the energy-compensation tables")
add_library(illum_shader_tables STATIC ${ILLUM_ENERGY_TABLES})
target_link_libraries(illum_shader_tables PRIVATE illum_core)
target_include_directories(illum_shader_tables PRIVATE ${PROJECT_SOURCE_DIR}/shaders)
illum_pic(illum_shader_tables)
target_link_libraries(illum_shaders INTERFACE illum_shader_tables)

illum_module(illum_scene scene/asset_search.cpp scene/auto_view.cpp scene/freeform_basis.cpp
  scene/freeform_surfaces.cpp scene/freeform_tessellation.cpp scene/mesh_builder.cpp
  scene/mesh_layout.cpp scene/model_loader.cpp scene/mtl_parser.cpp scene/obj_call.cpp
  scene/obj_chunk_parser.cpp scene/obj_merge.cpp scene/obj_parser.cpp scene/scene_file.cpp
  scene/spectral.cpp scene/supported_range.cpp scene/text_encoding.cpp scene/triangulate.cpp)
target_link_libraries(illum_scene PUBLIC illum_core illum_shaders tomlplusplus::tomlplusplus)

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
# Previews: the display encoding (OCIO) and PNG (libpng) for the display module, other formats
# (OIIO) for the imaging module; label text (FreeType) for the display module.
illum_library(illum_png_preview film/display_encode.cpp film/png_file.cpp)  # display module
target_link_libraries(illum_png_preview PUBLIC illum_film illum_color PkgConfig::PNG)
illum_library(illum_text film/text.cpp)  # display module
target_link_libraries(illum_text PUBLIC illum_core PkgConfig::FREETYPE)
illum_library(illum_preview film/preview.cpp)  # imaging module
target_link_libraries(illum_preview PUBLIC illum_png_preview PkgConfig::OIIO)

illum_library(illum_texture texture/displacement.cpp texture/image_check.cpp
  texture/png_decode.cpp texture/texture_cache.cpp texture/textures.cpp)  # module
# (texture also reads scene's header-only types, mtl_data.h and model.h; illum_scene is not
# position-independent and has nothing the module needs.)
target_link_libraries(illum_texture PUBLIC illum_core illum_color illum_shaders PkgConfig::OIIO
  PkgConfig::ZLIB PkgConfig::PNG)
if(ILLUM_SANITIZE)
  # OIIO 2.4's TextureSystem::destroy bug (tools/sanitizers/asan.supp, src/texture/textures.cpp).
  target_compile_definitions(illum_texture PRIVATE ILLUM_SANITIZED=1)
endif()

# A module the executable dlopen()s (src/imaging/): built into <build>/<libdir>/illum, hidden
# visibility, exporting only the entry point its version script names. Every symbol is resolved
# at link time, except in sanitizer builds: clang links the sanitizer runtime into executables
# only, and the module finds it there when loaded.
function(illum_loadable_module name map)
  list(TRANSFORM ARGN PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE illum_warnings)
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/${map})
  set_target_properties(${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${ILLUM_IMAGING_MODULE_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON LINK_DEPENDS ${script})
  target_link_options(${name} PRIVATE -Wl,--as-needed -Wl,--version-script=${script})
  if(NOT ILLUM_SANITIZE)
    target_link_options(${name} PRIVATE -Wl,-z,defs)
  endif()
endfunction()

# The imaging module: OpenImageIO (textures, non-EXR images, other preview formats) and the
# live page's HTTP server.
illum_loadable_module(illum_imaging imaging/module/imaging_module.map
  imaging/module/imaging_module.cpp imaging/module/live_server.cpp)
target_link_libraries(illum_imaging PRIVATE illum_texture illum_preview illum_shaders
  PkgConfig::HTTPLIB)
# The display module: PNG previews, the OCIO config and label text, without OpenImageIO
# (src/imaging/display_api.h); it loads in about 10 ms where the imaging module takes 0.25 s.
illum_loadable_module(illum_display imaging/module/display_module.map
  imaging/module/display_module.cpp)
target_link_libraries(illum_display PRIVATE illum_png_preview illum_text illum_shaders)

# The executable's loader for both.
illum_module(illum_imaging_client imaging/imaging.cpp)
target_link_libraries(illum_imaging_client PUBLIC illum_core illum_film illum_color_file
  illum_scene illum_shaders ${CMAKE_DL_LIBS})
target_compile_definitions(illum_imaging_client PRIVATE
  ILLUM_IMAGING_RELATIVE_PATH="${ILLUM_IMAGING_RELATIVE_DIR}/libillum_imaging.so"
  ILLUM_IMAGING_BUILD_PATH="$<TARGET_FILE:illum_imaging>"
  ILLUM_DISPLAY_RELATIVE_PATH="${ILLUM_IMAGING_RELATIVE_DIR}/libillum_display.so"
  ILLUM_DISPLAY_BUILD_PATH="$<TARGET_FILE:illum_display>")

illum_module(illum_accel accel/hit_refinement.cpp accel/ray_recorder.cpp accel/ray_scene.cpp)
target_link_libraries(illum_accel PUBLIC illum_core embree)

# lights: film for its image type (film/image.h), the imaging client to read environment maps.
illum_module(illum_lights lights/environment.cpp lights/light_set.cpp)
target_link_libraries(illum_lights PUBLIC illum_core illum_scene illum_film illum_imaging_client)

illum_module(illum_integrators integrators/camera_kernel.cpp integrators/classic.cpp
  integrators/diffuse_kernel.cpp integrators/material_textures.cpp integrators/materials.cpp
  integrators/matte_kernel.cpp integrators/path_tracer.cpp integrators/render_scene.cpp
  integrators/renderer.cpp)
target_link_libraries(illum_integrators PUBLIC illum_core illum_scene illum_accel illum_lights
  illum_imaging_client illum_shaders illum_film)

# lookdev: the shader ball stage, studio environment, sweeps and contact sheets (issue #10).
illum_module(illum_lookdev lookdev/contact_sheet.cpp lookdev/lookdev_stage.cpp
  lookdev/material_library.cpp lookdev/shader_ball.cpp lookdev/studio_environment.cpp
  lookdev/sweep.cpp)
target_link_libraries(illum_lookdev PUBLIC illum_integrators illum_lights illum_film
  illum_imaging_client illum_scene)

illum_module(illum_app_lib app/cli.cpp app/compare_command.cpp app/compare_files.cpp
  app/farm_cli.cpp app/farm_command.cpp app/farm_plan.cpp app/farm_scripts.cpp
  app/farm_status.cpp app/golden_case.cpp app/golden_report.cpp app/golden_suite.cpp
  app/html_report.cpp app/info_command.cpp app/json_stderr.cpp app/lookdev_command.cpp app/lookdev_live.cpp
  app/lookdev_page.cpp app/lookdev_scene.cpp app/lookdev_session.cpp app/merge_command.cpp
  app/output_checks.cpp app/progress.cpp app/read_roots.cpp app/render_command.cpp
  app/render_parts.cpp app/scene_setup.cpp app/shell_quote.cpp app/shorthands.cpp app/slurm.cpp
  app/studio.cpp app/subprocess.cpp app/test_command.cpp)
target_link_libraries(illum_app_lib PUBLIC illum_integrators illum_lookdev illum_film
  illum_imaging_client illum_scene CLI11::CLI11)

add_executable(illum ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(illum PRIVATE illum_app_lib illum_warnings)
# --as-needed: no DT_NEEDED for a library nothing in the executable uses.
target_link_options(illum PRIVATE -Wl,--as-needed)
set_target_properties(illum PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(illum illum_imaging illum_display)  # building illum builds what it loads

install(TARGETS illum RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS illum_imaging illum_display LIBRARY DESTINATION ${ILLUM_IMAGING_MODULE_DIR})
# The OCIO config the binary looks for at <prefix>/share/illum/ocio/config.ocio.
install(FILES ${PROJECT_SOURCE_DIR}/config/ocio/config.ocio
  DESTINATION ${CMAKE_INSTALL_DATADIR}/illum/ocio)
