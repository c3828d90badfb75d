# spa::nn: the network runtime (SPEC 7's networks, their layers and optimiser), torch-free, so
# that every build has it (the sanitizer build, the Python package without LibTorch). The
# learners (spa::learn) are written over it.
# the x86 kernels where the target is x86 (SPA_X86, cmake/SpaCompilerOptions.cmake); elsewhere
# the x86 names forward to the portable loops (small_gemm_no_x86.cpp), never picked
if(SPA_X86)
  set(SPA_SMALL_GEMM_ISA_SOURCES small_gemm_avx2.cpp small_gemm_avx512.cpp)
else()
  set(SPA_SMALL_GEMM_ISA_SOURCES small_gemm_no_x86.cpp)
endif()
add_library(spa_nn STATIC
  cpu_isa.cpp
  small_gemm.cpp
  ${SPA_SMALL_GEMM_ISA_SOURCES}
  fast_math.cpp
  flat_adam.cpp
  parameters.cpp
  layers.cpp
  mlp.cpp
)
add_library(spa::nn ALIAS spa_nn)
spa_export_library(spa_nn nn)
target_link_libraries(spa_nn PUBLIC spa::core PRIVATE $<BUILD_INTERFACE:spa_options>)
# the AVX-512 and AVX2 kernels are picked at run time (cpu_isa.cpp; SPA_ISA forces one), so only
# these files target those instruction sets. All builds give the same bits: their fmas are written out and spa_options turns off
# the compiler's own contraction (-ffp-contract=off). -fno-trapping-math lets GCC turn the tanh
# kernel's selects into vector blends, without which it does not vectorise (NaN still
# propagates: tested)
if(SPA_X86)
  set(SPA_AVX2_FLAGS -mavx2 -mfma)
  set(SPA_AVX512_FLAGS -mavx512f -mavx512vl -mfma -mprefer-vector-width=512)
else()
  # the ISA builds of fast_math_isa.cpp and flat_adam_isa.cpp are the portable kernels there, with no ISA flag
  # (never chosen: cpu_has is false); -O3 stands in so that no option list has an empty entry
  set(SPA_AVX2_FLAGS -O3)
  set(SPA_AVX512_FLAGS -O3)
endif()
set_source_files_properties(fast_math.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-trapping-math")
set_source_files_properties(small_gemm_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX2_FLAGS};-O3")
set_source_files_properties(small_gemm_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX512_FLAGS};-O3")
# Adam's loop vectorises only without errno on sqrt (its argument is never negative)
set_source_files_properties(flat_adam.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
set_source_files_properties(small_gemm.cpp PROPERTIES COMPILE_OPTIONS "-O3")

# the tanh kernels and Adam's loops: one source each, compiled once per instruction set (the
# function names take the suffix, isa_name.hpp); their objects go into spa_nn
foreach(isa avx2 avx512)
  string(TOUPPER ${isa} ISA)
  add_library(spa_nn_${isa} OBJECT fast_math_isa.cpp flat_adam_isa.cpp)
  target_compile_definitions(spa_nn_${isa} PRIVATE SPA_ISA_SUFFIX=${isa})
  target_link_libraries(spa_nn_${isa} PRIVATE spa::core spa_options)
  target_compile_options(spa_nn_${isa} PRIVATE ${SPA_${ISA}_FLAGS} -O3)
  target_sources(spa_nn PRIVATE $<TARGET_OBJECTS:spa_nn_${isa}>)
endforeach()
# as fast_math.cpp and flat_adam.cpp: the tanh kernel vectorises with -fno-trapping-math, Adam's
# loop without errno on sqrt
set_source_files_properties(fast_math_isa.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
set_source_files_properties(flat_adam_isa.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
