# URDF models everywhere a model is taken (models/urdf/: the project's UR5 and KR6 descriptions): model info
# and convert, fk, ik, render (non-empty, the robot where the camera sees it), workspace, simulate, and a
# scene whose [robot] model is a URDF run through the loop. Bad input: an unknown package, a missing mesh.
if(NOT ARKIN_HOST_PROGRAM)
  return()
endif()
set(urdf_models ${PROJECT_SOURCE_DIR}/models/urdf)
set(ur5_urdf ${urdf_models}/ur5/ur5.urdf)
set(kr6_urdf ${urdf_models}/kr6/kr6.urdf)
set(urdf_out ${CMAKE_CURRENT_BINARY_DIR}/urdf)
file(MAKE_DIRECTORY ${urdf_out})

add_test(NAME arkin_urdf_model_info
         COMMAND arkin model info ${ur5_urdf} --package-path ${urdf_models})
set_tests_properties(arkin_urdf_model_info PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "model ur5 .*forearm_link .*forearm_mm.stl.*dof 6\nmobility 6")

# ROS_PACKAGE_PATH alone finds the package; without either the error names the link and the package.
add_test(NAME arkin_urdf_ros_package_path
         COMMAND ${CMAKE_COMMAND} -E env ROS_PACKAGE_PATH=/no/such:${urdf_models} $<TARGET_FILE:arkin> model info ${kr6_urdf})
set_tests_properties(arkin_urdf_ros_package_path PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "model kr6 .*closed-form ik spherical")
# A copy of the URDF outside its package, with no package path: the package is named as not found.
add_test(NAME arkin_urdf_unknown_package
         COMMAND ${CMAKE_COMMAND} -E env --unset=ROS_PACKAGE_PATH sh -c "d=\$(mktemp -d) && cp ${ur5_urdf} \$d/ur5.urdf && $<TARGET_FILE:arkin> fk --model \$d/ur5.urdf 0 0 0 0 0 0 2>&1 || echo exit-nonzero")
set_tests_properties(arkin_urdf_unknown_package PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "ur5.urdf: link \"[a-z_0-9]+\": visual mesh package://arkin_ur5/meshes/[a-z_0-9]+\\.[a-z]+: package \"arkin_ur5\" not found.*exit-nonzero")

# fk from the URDF and from its converted TOML print the same pose (the gtest checks 1e-12 over 40 samples).
add_test(NAME arkin_urdf_convert_and_fk
         COMMAND ${CMAKE_COMMAND} -DARKIN=$<TARGET_FILE:arkin> -DURDF=${ur5_urdf} -DPACKAGES=${urdf_models}
                 -DOUT=${urdf_out}/ur5_converted.toml -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks/urdf_convert_check.cmake)
set_tests_properties(arkin_urdf_convert_and_fk PROPERTIES LABELS "unit;cli")

# IK on the URDF arms: the KR6's closed form (recognised from the axes) and the UR5 by damped least squares.
add_test(NAME arkin_urdf_ik_kr6_closed_form
         COMMAND arkin ik --model ${kr6_urdf} --package-path ${urdf_models} --method closed
                 -- 0.524680782 0.166912017 0.598065003 0.864524221 0.064493643 0.491592103 0.082314312)
# (the tool pose of q = 0.3 0.2 0.3 0.1 0.5 0.2, which some branch finds again)
set_tests_properties(arkin_urdf_ik_kr6_closed_form PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "status ok.*pos_err_m [0-9.]+e-(0[7-9]|1[0-9])")
# --package-path takes one folder per occurrence: the joint values after it stay joint values.
add_test(NAME arkin_urdf_fk_package_path_then_q
         COMMAND arkin fk --model ${kr6_urdf} --package-path ${urdf_models} 0.3 0.2 0.3 0.1 0.5 0.2)
set_tests_properties(arkin_urdf_fk_package_path_then_q PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "tool position_m 0.5246807[0-9]+ 0.1669120[0-9]+ 0.5980650")
add_test(NAME arkin_urdf_ik_ur5
         COMMAND arkin ik --model ${ur5_urdf} --package-path ${urdf_models} --method auto -- 0.4 0.2 0.3 0 1 0 0)
set_tests_properties(arkin_urdf_ik_ur5 PROPERTIES LABELS "unit;cli"
                     PASS_REGULAR_EXPRESSION "status ok.*method closed \\(UR type")
# The URDF's own package without any package path: found from the file's folder (package.xml).
add_test(NAME arkin_urdf_own_package
         COMMAND ${CMAKE_COMMAND} -E env --unset=ROS_PACKAGE_PATH $<TARGET_FILE:arkin> model info ${ur5_urdf})
set_tests_properties(arkin_urdf_own_package PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "UR type")

# render: every mesh format of the two robots drawn; the robot's pixels in a plausible box of the image.
foreach(robot ur5 kr6)
  add_test(NAME arkin_urdf_render_${robot}
           COMMAND ${CMAKE_COMMAND} -DARKIN=$<TARGET_FILE:arkin> -DMODEL=${urdf_models}/${robot}/${robot}.urdf
                   -DPACKAGES=${urdf_models} -DOUT=${urdf_out}/render_${robot}.png
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks/urdf_render_check.cmake)
  set_tests_properties(arkin_urdf_render_${robot} PROPERTIES LABELS "unit;cli")
endforeach()
# A model without visuals (the shipped UR5 TOML) is drawn as its link capsules, not as two axes.
add_test(NAME arkin_render_proxies_ur5_toml
         COMMAND ${CMAKE_COMMAND} -DARKIN=$<TARGET_FILE:arkin> -DMODEL=${PROJECT_SOURCE_DIR}/models/ur5.toml
                 -DOUT=${urdf_out}/render_ur5_toml.png -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks/urdf_render_check.cmake)
set_tests_properties(arkin_render_proxies_ur5_toml PROPERTIES LABELS "unit;cli")

add_test(NAME arkin_urdf_workspace
         COMMAND arkin workspace --model ${kr6_urdf} --package-path ${urdf_models} --samples 300
                 --out ${urdf_out}/workspace_kr6.png)
set_tests_properties(arkin_urdf_workspace PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "radial_m min [0-9.]+ max 0\\.[89][0-9]*.*wrote")

add_test(NAME arkin_urdf_simulate
         COMMAND arkin simulate --model ${kr6_urdf} --package-path ${urdf_models} --script ${PROJECT_SOURCE_DIR}/models/scripts/kr6_reach.toml
                 --duration 0.2 --dt 0.001 --quiet
                 --out ${urdf_out}/kr6_fall.csv)
set_tests_properties(arkin_urdf_simulate PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "wrote [^\n]*kr6_fall.csv")

# The loop on a scene whose [robot] model is a URDF (package_paths in the scene): 60 frames, no allocation after
# freeze, CAN streamed to the virtual arm and quick-stopped at the end.
add_test(NAME arkin_urdf_scene_run
         COMMAND sh -c "$<TARGET_FILE:arkin> run --scene ${PROJECT_SOURCE_DIR}/scenes/ur5_urdf.toml --lockstep --frames 60 --sink none --quiet --summary ${urdf_out}/ur5_urdf_summary.json --latency-png ${urdf_out}/ur5_urdf_latency.png && python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_loop_summary.py ${urdf_out}/ur5_urdf_summary.json --frames 60 --can && echo scene-ok")
set_tests_properties(arkin_urdf_scene_run PROPERTIES LABELS "unit;cli;loop" PASS_REGULAR_EXPRESSION "scene-ok")

# The committed URDFs and meshes are what models/urdf/make_models.py writes (regenerate after changing it).
add_test(NAME urdf_models_match_their_generator
         COMMAND sh -c "rm -rf ${urdf_out}/generated && python3 ${urdf_models}/make_models.py --out ${urdf_out}/generated && diff -r ${urdf_out}/generated/ur5 ${urdf_models}/ur5 && diff -r ${urdf_out}/generated/kr6 ${urdf_models}/kr6 && echo generated-same")
set_tests_properties(urdf_models_match_their_generator PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "generated-same")

# Bad input: a URDF whose mesh is missing, and one that is not well-formed XML: clear messages, non-zero exit.
set(urdf_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME arkin_urdf_missing_mesh
         COMMAND sh -c "$<TARGET_FILE:arkin> render --model ${urdf_data}/missing_mesh.urdf --q 0 --pose 0 0 2 1 0 0 0 --out ${urdf_out}/never.png 2>&1 || echo exit-nonzero")
set_tests_properties(arkin_urdf_missing_mesh PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "missing_mesh.urdf: link \"arm\": visual: [^\n]*meshes/no_such_arm.dae: cannot read mesh[^\n]*\n.*exit-nonzero")
add_test(NAME arkin_urdf_malformed
         COMMAND sh -c "$<TARGET_FILE:arkin> model info ${urdf_data}/unclosed.urdf 2>&1 || echo exit-nonzero")
set_tests_properties(arkin_urdf_malformed PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "unclosed.urdf: not a valid URDF[^\n]*\n.*exit-nonzero")
