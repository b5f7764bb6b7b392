sphdrop_add_test(test_core_kernels SOURCES kernels/test_kernels.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_eos SOURCES eos/test_van_der_waals.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_neighbors SOURCES neighbors/test_neighbor_list.cpp neighbors/test_unit_arena.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_physics SOURCES physics/test_adke.cpp physics/test_lattice_state.cpp
  physics/test_pair_forces.cpp physics/test_conservation.cpp physics/test_force_consistency.cpp
  physics/test_second_derivatives.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_config SOURCES config/test_schema.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_analysis SOURCES analysis/test_analysis.cpp analysis/test_final_state.cpp
  analysis/test_statistics.cpp analysis/test_oscillation_fit.cpp analysis/test_capillary_theory.cpp
  analysis/test_drop_state.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_run SOURCES run/test_run_driver.cpp run/test_work_estimate.cpp io/test_checkpoint.cpp
  io/test_fields.cpp io/test_energy_table.cpp io/test_atomic_file.cpp io/test_vtp.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_scenarios SOURCES test_scenarios.cpp test_diagnostics.cpp test_pair_loop.cpp
  test_lane_pair_pass.cpp test_record_vector.cpp test_right_hand_side.cpp LIBS sphdrop_core LABELS core)
# the lane primitives with the engine's instruction set, and without any (their portable code)
sphdrop_add_test(test_core_lanes SOURCES test_lanes.cpp LIBS sphdrop_core LABELS core)
sphdrop_add_test(test_core_lanes_generic SOURCES test_lanes.cpp LABELS core)
target_include_directories(test_core_lanes_generic PRIVATE ${PROJECT_SOURCE_DIR})
