# The frame's dynamics (rates of the target stream, RNEA torques and reactions, points' motion, arrow scales).
arkin_test(frame_dynamics_test SOURCES frame_dynamics_test.cpp DEPS arkin::firmware LABELS core)
target_compile_definitions(frame_dynamics_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
arkin_test(dynamic_follower_test SOURCES dynamic_follower_test.cpp DEPS arkin::firmware LABELS core)
target_compile_definitions(dynamic_follower_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
