add_library(sphdrop_core
  config/schema.cpp
  config/run_config.cpp
  eos/van_der_waals.cpp
  neighbors/neighbor_list.cpp
  io/atomic_file.cpp
  io/energy_table.cpp
  io/fields.cpp
  io/vtp.cpp
  io/checkpoint.cpp
  io/energy_log.cpp
  diagnostics.cpp
  scenarios.cpp
  deformation.cpp
  run/run_driver.cpp
  run/output_manifest.cpp
  run/work_estimate.cpp
  run/openmp_waiting.cpp
  analysis/analysis.cpp
  analysis/final_state.cpp
  right_hand_side.cpp
  analysis/drop_state.cpp
  analysis/oscillation_fit.cpp
  analysis/statistics.cpp
  simulation.cpp
  parallel.cpp
)
target_link_libraries(sphdrop_core PUBLIC sphdrop_options Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX Threads::Threads)
add_library(sphdrop::core ALIAS sphdrop_core)
# glibc's vector math library (part of libc6): e^x and log x four lanes at a time for the
# smoothing lengths (core/lanes.h); without it each lane takes std::exp and std::log
find_library(SPHDROP_LIBMVEC mvec)
if(SPHDROP_LIBMVEC)
  target_link_libraries(sphdrop_core PUBLIC ${SPHDROP_LIBMVEC})
  target_compile_definitions(sphdrop_core PUBLIC SPHDROP_LIBMVEC=1)
endif()
sphdrop_precompile(sphdrop_core <Eigen/Core> <nlohmann/json.hpp> <vector> <string> <cmath>
  <algorithm>)
