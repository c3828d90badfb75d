# Language level, ccache, warnings and sanitizers, applied to every spa target through spa_options.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_program(SPA_CCACHE ccache)
if(SPA_CCACHE)
  # paths relative to the source tree in ccache's keys, so that a clone elsewhere (CI's fresh
  # clone of the same commit) reuses what a build of another clone left in the cache; NOHASHDIR:
  # a -g build (the sanitizer one) would otherwise key on the working directory, a clone's own;
  # the sloppiness lets ccache cache the torch target's precompiled header and the units that use
  # it (without it, every build recompiles them, ~2 minutes on 2 cores)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
      CCACHE_NOHASHDIR=1 CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${SPA_CCACHE})
endif()

# x86 targets get the AVX2 and AVX-512 kernels (picked at run time, libspa/nn/cpu_isa.hpp); any
# other target (ARM, ...) builds the portable loops only
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i[3-6]86)$")
  set(SPA_X86 ON)
else()
  set(SPA_X86 OFF)
endif()

add_library(spa_options INTERFACE)
target_compile_options(spa_options INTERFACE -Wall -Wextra -Wpedantic)
# no multiply-add is fused unless the source writes one (std::fma, exact_fma, an intrinsic): GCC
# fuses wherever it likes once a file targets FMA (the kernels' -mfma and -mavx512f, Adam's
# target_clones, a -march=native build), and results would then depend on the instruction set a
# file was built for (docs/performance.md, "Same bits on every CPU"). The baseline x86-64 build
# has no FMA, so this changes nothing there
target_compile_options(spa_options INTERFACE -ffp-contract=off)
if(SPA_WARNINGS_AS_ERRORS)
  target_compile_options(spa_options INTERFACE -Werror)
endif()
if(SPA_SANITIZE)
  target_compile_options(spa_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
  target_link_options(spa_options INTERFACE -fsanitize=address,undefined)
endif()
