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

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
  ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
illum_module(illum_core core)
target_include_directories(illum_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
illum_link(illum_core fmt::fmt TBB::tbb Threads::Threads)
target_include_directories(illum_core PUBLIC ${FAST_FLOAT_INCLUDE_DIR})

add_library(illum_shaders INTERFACE)
target_include_directories(illum_shaders INTERFACE ${PROJECT_SOURCE_DIR}/shaders ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(illum_shaders INTERFACE illum_core)

illum_module(illum_scene scene)
illum_link(illum_scene illum_core tomlplusplus::tomlplusplus)

illum_module(illum_color color)
illum_link(illum_color illum_core PkgConfig::OCIO)
if(TARGET illum_color)
  get_target_property(_t illum_color TYPE)
  if(NOT _t STREQUAL "INTERFACE_LIBRARY")
    target_compile_definitions(illum_color PRIVATE
      ILLUM_SOURCE_OCIO_CONFIG="${PROJECT_SOURCE_DIR}/config/ocio/config.ocio")
  endif()
endif()

illum_module(illum_texture texture)
illum_link(illum_texture illum_core illum_color illum_scene PkgConfig::OIIO)

illum_module(illum_film film)
illum_link(illum_film illum_core illum_color OpenEXR::OpenEXR Imath::Imath
  PkgConfig::OIIO)

illum_module(illum_accel accel)
illum_link(illum_accel illum_core illum_scene embree)

illum_module(illum_lights lights)
illum_link(illum_lights illum_core illum_scene illum_shaders illum_film)

illum_module(illum_integrators integrators)
illum_link(illum_integrators illum_core illum_scene illum_accel illum_lights illum_texture
  illum_shaders illum_film)

illum_module(illum_app_lib app)
illum_link(illum_app_lib illum_integrators illum_film illum_color illum_scene
  CLI11::CLI11)


add_executable(illum ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(illum PRIVATE illum_app_lib)
set_target_properties(illum PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(GNUInstallDirs)
install(TARGETS illum RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The OCIO config the binary looks for at <prefix>/share/illum/ocio/config.ocio.
install(FILES ${PROJECT_SOURCE_DIR}/config/ocio/config.ocio
  DESTINATION ${CMAKE_INSTALL_DATADIR}/illum/ocio)
