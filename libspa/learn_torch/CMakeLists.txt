# spa::learn_torch: the torch backend (learner.backend = torch: the networks as torch::nn modules,
# autograd, torch::optim::Adam; the attention critic) and the state-dict export. The only target
# of the learners that links LibTorch; its public header (torch_backend.hpp) does not include torch.
add_library(spa_learn_torch STATIC
  torch_modules.cpp
  torch_backend.cpp
  torch_export.cpp
)
add_library(spa::learn_torch ALIAS spa_learn_torch)
spa_export_library(spa_learn_torch learn_torch)
target_link_libraries(spa_learn_torch PUBLIC spa::learn ${TORCH_LIBRARIES} PRIVATE $<BUILD_INTERFACE:spa_options>)
# torch/torch.h costs ~20 s per translation unit; parse it once
target_precompile_headers(spa_learn_torch PRIVATE <torch/torch.h>)
if(SPA_CCACHE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # ccache caches a unit that includes a GCC precompiled header only when told where it went
  target_compile_options(spa_learn_torch PRIVATE -fpch-preprocess)
endif()
