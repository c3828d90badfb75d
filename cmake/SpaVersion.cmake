# Run at every build (the spa_version target): writes OUT, the definitions of core/version.hpp,
# with the project's version and the commit the tree is at (git describe --always --dirty; "unknown"
# outside a git checkout). configure_file leaves OUT untouched when nothing changed, so nothing
# rebuilds unless the commit did.
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE SPA_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR SPA_COMMIT STREQUAL "")
  set(SPA_COMMIT unknown)
endif()
configure_file("${SRC}/libspa/core/version.cpp.in" "${OUT}" @ONLY)
