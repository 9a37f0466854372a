# texkitTextures.cmake: texture build steps for projects that use texkit.
#
# find_package(texkit) includes this module; a project that adds texkit with
# add_subdirectory() can include(${texkit_SOURCE_DIR}/cmake/texkitTextures.cmake).
#
#   texkit_add_textures(TARGET name
#                       OUTPUT_DIR dir                 # relative: to the binary dir
#                       SOURCES a.png b.exr ...        # relative: to the source dir
#                       [MODE mipmap]                  # texgen subcommand, or texconv
#                       [OPTIONS --filter kaiser ...]  # passed to every step
#                       [OUTPUT_EXTENSION .exr]        # default .exr
#                       [THREADS n]                    # per step; default 1, 0 = all cores
#                       [DEPENDS files...]             # extra inputs of every step
#                       [JOB_POOL pool]                # Ninja job pool for the steps
#                       [OUTPUT_VARIABLE var]          # receives the list of outputs
#                       [EXCLUDE_FROM_ALL])
#
# One build step (add_custom_command) per source writes OUTPUT_DIR/<name><ext>, where
# <name> is the source's file name without its last extension; the custom target
# `name` depends on all of them and is built by default unless EXCLUDE_FROM_ALL. Each
# step depends on its source, the tool binary, the DEPENDS files and a small file
# holding its command line (<binary dir>/texkit_textures/<target>/<name>.cmdline,
# rewritten only when the command changes). So a changed source or option rebuilds that
# texture only, and both Ninja and Makefiles rebuild it (Ninja also tracks commands
# itself; Make needs the file). Steps are independent, so `cmake --build -j N` runs
# them in parallel; THREADS 1 keeps N steps from each using every core. The outputs
# are listed in the target's TEXKIT_OUTPUTS property.
include_guard(GLOBAL)

function(texkit_add_textures)
  cmake_parse_arguments(PARSE_ARGV 0 TK "EXCLUDE_FROM_ALL"
    "TARGET;OUTPUT_DIR;MODE;OUTPUT_EXTENSION;THREADS;JOB_POOL;OUTPUT_VARIABLE"
    "SOURCES;OPTIONS;DEPENDS")
  if(TK_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "texkit_add_textures: unknown arguments: ${TK_UNPARSED_ARGUMENTS}")
  endif()
  foreach(_req TARGET OUTPUT_DIR SOURCES)
    if(NOT TK_${_req})
      message(FATAL_ERROR "texkit_add_textures: ${_req} is required")
    endif()
  endforeach()
  if(NOT TK_MODE)
    set(TK_MODE mipmap)
  endif()
  if(NOT DEFINED TK_OUTPUT_EXTENSION)
    set(TK_OUTPUT_EXTENSION .exr)
  endif()
  if(NOT DEFINED TK_THREADS)
    set(TK_THREADS 1)
  endif()
  if(NOT TK_MODE MATCHES "^[a-z][a-z0-9_-]*$" OR TK_MODE STREQUAL "batch")
    message(FATAL_ERROR "texkit_add_textures: bad MODE '${TK_MODE}'")
  endif()

  # The tool: the installed package's imported targets, or texkit's own targets when
  # it is part of this build.
  if(TK_MODE STREQUAL "texconv")
    set(_candidates texkit::texconv texconv)
    set(_sub)
  else()
    set(_candidates texkit::texgen texgen)
    set(_sub ${TK_MODE})
  endif()
  set(_tool)
  foreach(_c ${_candidates})
    if(TARGET ${_c})
      set(_tool ${_c})
      break()
    endif()
  endforeach()
  if(NOT _tool)
    message(FATAL_ERROR "texkit_add_textures: no ${_candidates} target "
                        "(find_package(texkit) first)")
  endif()

  cmake_path(ABSOLUTE_PATH TK_OUTPUT_DIR BASE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
             NORMALIZE OUTPUT_VARIABLE _outdir)
  set(_cmddir "${CMAKE_CURRENT_BINARY_DIR}/texkit_textures/${TK_TARGET}")
  # An in-tree tool is also a target-level dependency, so it is built first.
  set(_tool_dep "$<TARGET_FILE:${_tool}>")
  get_target_property(_imported ${_tool} IMPORTED)
  if(NOT _imported)
    list(APPEND _tool_dep ${_tool})
  endif()
  set(_threads)
  if(NOT TK_THREADS EQUAL 0)
    set(_threads --threads ${TK_THREADS})
  endif()
  set(_pool)
  if(TK_JOB_POOL)
    set(_pool JOB_POOL ${TK_JOB_POOL})
  endif()

  set(_outputs)
  set(_names)
  foreach(_src ${TK_SOURCES})
    cmake_path(ABSOLUTE_PATH _src BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" NORMALIZE
               OUTPUT_VARIABLE _abs)
    cmake_path(GET _abs STEM LAST_ONLY _name)
    if(_name IN_LIST _names)
      message(FATAL_ERROR "texkit_add_textures(${TK_TARGET}): two sources are named "
                          "'${_name}'; outputs would collide in ${_outdir}")
    endif()
    list(APPEND _names ${_name})
    set(_out "${_outdir}/${_name}${TK_OUTPUT_EXTENSION}")
    set(_args ${_sub} "${_abs}" -o "${_out}" ${TK_OPTIONS} -q ${_threads})
    # Rewritten only when the text changes (file(CONFIGURE) compares first), so the step
    # reruns on an option change under every generator.
    set(_cmdfile "${_cmddir}/${_name}.cmdline")
    string(REPLACE ";" "\n" _text "${TK_MODE}\n${_args}")
    file(CONFIGURE OUTPUT "${_cmdfile}" CONTENT "${_text}\n" @ONLY)
    add_custom_command(
      OUTPUT "${_out}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_outdir}"
      COMMAND "$<TARGET_FILE:${_tool}>" ${_args}
      DEPENDS "${_abs}" "${_cmdfile}" ${_tool_dep} ${TK_DEPENDS}
      COMMENT "texkit ${TK_MODE} ${_name}${TK_OUTPUT_EXTENSION}"
      ${_pool}
      VERBATIM)
    list(APPEND _outputs "${_out}")
  endforeach()

  set(_all ALL)
  if(TK_EXCLUDE_FROM_ALL)
    set(_all)
  endif()
  add_custom_target(${TK_TARGET} ${_all} DEPENDS ${_outputs})
  set_property(TARGET ${TK_TARGET} PROPERTY TEXKIT_OUTPUTS "${_outputs}")
  if(TK_OUTPUT_VARIABLE)
    set(${TK_OUTPUT_VARIABLE} "${_outputs}" PARENT_SCOPE)
  endif()
endfunction()
