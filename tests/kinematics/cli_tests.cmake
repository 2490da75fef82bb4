# The kinematics subcommands of `arkin`, run as ctest tests (host only: `arkin` needs CLI11).
if(NOT ARKIN_HOST_PROGRAM)
  return()
endif()
set(models ${PROJECT_SOURCE_DIR}/models)
set(out ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME arkin_model_info_seed_arm COMMAND arkin model info ${models}/seed_arm.toml)
set_tests_properties(arkin_model_info_seed_arm PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "wrist +spherical.*dof 6.*mobility 6 .*closed-form ik spherical wrist")

add_test(NAME arkin_model_info_rejects_malformed COMMAND arkin model info ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_model.toml)
set_tests_properties(arkin_model_info_rejects_malformed PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "bad_model.toml:[0-9]+: body\\[0\\].mass: expected a positive number, got 0")

# Seed arm straight up: tool 0.68 m above the flange.
add_test(NAME arkin_fk_seed_arm_zero COMMAND arkin fk --model ${models}/seed_arm.toml 0 0 0 0 0 0)
set_tests_properties(arkin_fk_seed_arm_zero PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "tool position_m 0.000000000 0.000000000 0.680000000 quaternion_wxyz 1.000000000")

add_test(NAME arkin_fk_wrong_count COMMAND arkin fk --model ${models}/seed_arm.toml 0 0)
set_tests_properties(arkin_fk_wrong_count PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)

# A UR5 pose from q = (0.1, -0.5, 0.6, -0.3, 0.4, 0.2), solved back in closed form on the nearest branch.
add_test(NAME arkin_ik_ur5_closed COMMAND arkin ik --model ${models}/ur5.toml --method closed --seed 0 -0.4 0.5 -0.2 0.3 0.1
         -- -0.790948786 -0.265241542 0.167359074 0.726901054 0.671152506 -0.104266837 -0.101477084)
set_tests_properties(arkin_ik_ur5_closed PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "status ok.*q 0.0999999[0-9]+ -0.49999999[0-9] 0.59999999[0-9] -0.29999999[0-9] 0.39999999[0-9] 0.20000000[0-9]")

add_test(NAME arkin_ik_panda_dls COMMAND arkin ik --model ${models}/panda.toml --method dls -- 0.4 0.1 0.5 0 1 0 0)
set_tests_properties(arkin_ik_panda_dls PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "status ok.*iterations")

add_test(NAME arkin_ik_unreachable COMMAND arkin ik --model ${models}/seed_arm.toml -- 3 0 0 1 0 0 0)
set_tests_properties(arkin_ik_unreachable PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)

add_test(NAME arkin_ik_batch COMMAND arkin ik --model ${models}/puma560.toml --batch
         ${CMAKE_CURRENT_SOURCE_DIR}/data/puma_targets.csv --out ${out}/puma_solutions.csv)
set_tests_properties(arkin_ik_batch PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "3 of 4 targets solved")

add_test(NAME arkin_simulate_seed_arm COMMAND arkin simulate --model ${models}/seed_arm.toml
         --script ${models}/scripts/seed_arm_wave.toml --duration 0.5 --dt 0.001 --out ${out}/seed_wave.csv)
set_tests_properties(arkin_simulate_seed_arm PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "wrote 501 samples")

# The UR10 written as ur_description writes it (xyz/rpy, no DH): the UR closed form is recognised from its axes.
add_test(NAME arkin_model_info_ur10_urdf_style COMMAND arkin model info ${models}/ur10_urdf_style.toml)
set_tests_properties(arkin_model_info_ur10_urdf_style PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "dof 6.*closed-form ik UR type.*equivalent dh d1 0.1273 a2 -0.612 a3 -0.5723 d4 0.163941 d5 0.1157 d6 0.0922")
# q = (0.1, -0.5, 0.6, -0.3, 0.4, 0.2) on the UR10, solved back in closed form.
add_test(NAME arkin_ik_ur10_urdf_style_closed COMMAND arkin ik --model ${models}/ur10_urdf_style.toml --method closed
         --seed 0 -0.4 0.5 -0.2 0.3 0.1 -- -1.134032672 -0.363895140 0.257313160 0.726901054 0.671152506 -0.104266837
         -0.101477084)
set_tests_properties(arkin_ik_ur10_urdf_style_closed PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "status ok.*method closed \\(UR type.*q 0.(09999|10000)[0-9]* -0.(49999|50000)[0-9]* 0.(59999|60000)[0-9]* -0.(29999|30000)[0-9]* 0.(39999|40000)[0-9]* 0.(19999|20000)[0-9]*")
