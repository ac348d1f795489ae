# marvel_project_files(<out> <source_dir> <pathspec>...): the files git tracks (and untracked,
# not ignored ones) under the checkout that match the pathspecs, as absolute paths. The checks
# scan exactly the project's own files this way, never build trees or stray files.
function(marvel_project_files out source_dir)
  find_program(MARVEL_GIT git REQUIRED)
  execute_process(
    COMMAND "${MARVEL_GIT}" -C "${source_dir}" ls-files --cached --others --exclude-standard
            -- ${ARGN}
    OUTPUT_VARIABLE listing RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cannot list the project's files with git in ${source_dir}: ${err}")
  endif()
  string(REGEX MATCHALL "[^\n]+" relative "${listing}")
  set(files "")
  foreach(f IN LISTS relative)
    if(EXISTS "${source_dir}/${f}")
      list(APPEND files "${source_dir}/${f}")
    endif()
  endforeach()
  set(${out} "${files}" PARENT_SCOPE)
endfunction()
