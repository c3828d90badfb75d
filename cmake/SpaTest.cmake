# spa_add_test(NAME <name> SOURCES <files...> LIBS <targets...>)
# One Catch2 executable per module, registered with ctest under its own name.
function(spa_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE spa_test_main ${ARG_LIBS} spa_options)
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME} --order decl)
  set_tests_properties(${ARG_NAME} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endfunction()
