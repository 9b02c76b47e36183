# Compiles GLSL compute shaders to SPIR-V at build time. Each shader becomes a header
# <build>/shaders/<stem>.spv.h holding `const uint32_t <stem>_spv[]`, so the binary carries
# its kernels and no .spv is installed or committed. glslang writes a depfile, so editing a
# shared include under shaders/include rebuilds exactly the shaders that use it.
function(rotowarp_compile_shaders target)
  set(out_dir ${CMAKE_BINARY_DIR}/shaders)
  file(MAKE_DIRECTORY ${out_dir})
  set(outputs)
  foreach(src ${ARGN})
    get_filename_component(stem ${src} NAME_WE)
    set(header ${out_dir}/${stem}.spv.h)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -I${CMAKE_SOURCE_DIR}/shaders/include
              --vn ${stem}_spv --depfile ${header}.d -o ${header} ${src}
      DEPENDS ${src}
      DEPFILE ${header}.d
      COMMENT "glslang ${stem}.comp"
      VERBATIM)
    list(APPEND outputs ${header})
  endforeach()
  add_custom_target(${target} DEPENDS ${outputs})
endfunction()
