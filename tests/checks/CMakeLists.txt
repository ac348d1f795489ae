# Source and layering checks, run as CTest tests (label check).
find_program(MARVEL_NM NAMES nm REQUIRED)
find_program(MARVEL_CLANG_FORMAT NAMES clang-format clang-format-14)

add_test(NAME "check: core contract (no OS/I-O headers, no exceptions/RTTI, no heap symbols)"
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DCORE_LIB=$<TARGET_FILE:marvel_core> -DNM=${MARVEL_NM}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_contract.cmake)
add_test(NAME "check: layers include one way"
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties("check: core contract (no OS/I-O headers, no exceptions/RTTI, no heap symbols)"
  "check: layers include one way" PROPERTIES LABELS "check;unit")
if(MARVEL_CLANG_FORMAT)
  add_test(NAME "check: clang-format"
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DCLANG_FORMAT=${MARVEL_CLANG_FORMAT} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  set_tests_properties("check: clang-format" PROPERTIES LABELS check)
endif()
