arkin_test(base_containers_test SOURCES static_vector_test.cpp spsc_ring_test.cpp triple_buffer_test.cpp
           DEPS arkin::base LABELS core)
arkin_test(base_types_test SOURCES image_view_test.cpp status_test.cpp pose_test.cpp camera_test.cpp
           latency_histogram_test.cpp DEPS arkin::base LABELS core)
arkin_test(heap_guard_test SOURCES heap_guard_test.cpp DEPS arkin::base LABELS core)
arkin_test(config_reader_test SOURCES config_reader_test.cpp DEPS arkin::config LABELS core)
