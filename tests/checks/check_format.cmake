# Checks that every C++ file of the project is formatted with the repository's .clang-format.
# Run: cmake -DSOURCE_DIR=... -DCLANG_FORMAT=... -P check_format.cmake
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/project_files.cmake")
set(specs "")
foreach(dir core hal drivers sim boards firmware tools tests)
  list(APPEND specs "${dir}/*.hpp" "${dir}/*.cpp")
endforeach()
marvel_project_files(files "${SOURCE_DIR}" ${specs})
execute_process(COMMAND "${CLANG_FORMAT}" --dry-run --Werror --style=file ${files}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "files not formatted (run clang-format -i on them):\n${err}")
endif()
list(LENGTH files n)
message(STATUS "${n} files formatted")
