# DDS tests, loopback only, each test on its own domain id: the transport (test_dds_transport) and the
# component executables in separate processes (test_dds_nodes, test_dds_netns), slict_record (test_dds_record),
# DDS Security (test_dds_security), crash recovery with keyframe stores (test_dds_persist).
# The ids are a base (SLICT_TEST_DOMAIN_BASE, tests/CMakeLists.txt) plus each test's offset (domains.hpp).
slict_test(test_dds_transport SOURCES test_transport.cpp DEPS slict_dds LABELS dds)
target_compile_definitions(test_dds_transport PRIVATE SLICT_TEST_DOMAIN_BASE=${SLICT_TEST_DOMAIN_BASE})

# The multi-process tests: the executables they start, by path.
function(slict_dds_process_test name source)
  slict_test(${name} SOURCES ${source} DEPS slict_dds slict_eval_lib LABELS dds)
  target_compile_definitions(${name} PRIVATE SLICT_TEST_DOMAIN_BASE=${SLICT_TEST_DOMAIN_BASE}
    SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>"
    SLICT_OFFLINE_BIN="$<TARGET_FILE:slict_offline>"
    SLICT_PLAY_BIN="$<TARGET_FILE:slict_play>"
    SLICT_ODOMETRY_BIN="$<TARGET_FILE:slict_odometry_bin>"
    SLICT_MAP_SERVER_BIN="$<TARGET_FILE:slict_map_server>"
    SLICT_LOOP_SERVER_BIN="$<TARGET_FILE:slict_loop_server>"
    SLICT_CONTAINER_BIN="$<TARGET_FILE:slict_container>")
  add_dependencies(${name} slict_sim slict_offline slict_play slict_odometry_bin slict_map_server slict_loop_server
    slict_container)
endfunction()
slict_dds_process_test(test_dds_nodes test_nodes.cpp)
slict_dds_process_test(test_dds_netns test_netns.cpp)
# Crash recovery: the map server SIGKILLed and restarted on its keyframe store during a run, held stopped
# for 30 s, the loop server restarted on its store, stores that are not stores (domain offsets 5 to 9); in process,
# a map server with 2 keyframe clouds in memory against one with all (offset 14) and a loop server with 3
# keyframes' points in memory against one with all (15 and 16).
slict_dds_process_test(test_dds_persist test_persist.cpp)
target_link_libraries(test_dds_persist PRIVATE slict_mapping_io slict_app slict_loop_node slict_map_server_node)
# The loop server's acknowledgements: held stopped, killed and restarted on its store once or 20 times at random,
# during a run; its pose graph and corrections afterwards against a loop server that never stopped (domain
# offsets 19, 20, 28 to 30, 48).
slict_dds_process_test(test_dds_loop_delivery test_loop_delivery.cpp)
target_link_libraries(test_dds_loop_delivery PRIVATE slict_mapping_io slict_app slict_loop_node)
target_link_libraries(test_dds_netns PRIVATE slict_mapping_io)
# The map server's query services: in-process answers over the same keyframes, bad requests, and queries
# while slict_play + slict_odometry feed the server (checked against the states its test hook saves).
slict_dds_process_test(test_dds_map_queries test_map_queries.cpp)
target_link_libraries(test_dds_map_queries PRIVATE slict_mapping_io slict_app)

# slict_record as a child process; the MCAP it writes is read back by slict_io and, when node and npm exist,
# by @mcap/core and @foxglove/rosmsg2-serialization from the pinned tests/fixtures/npm (installed by
# tests/io_ros2's slict_test_npm target).
slict_test(test_dds_record SOURCES test_record.cpp DEPS slict_dds slict_io slict_record_lib LABELS dds)
target_compile_definitions(test_dds_record PRIVATE SLICT_TEST_DOMAIN_BASE=${SLICT_TEST_DOMAIN_BASE}
  SLICT_RECORD_BIN="$<TARGET_FILE:slict_record>")
add_dependencies(test_dds_record slict_record)
find_program(SLICT_NODE_EXECUTABLE node)
find_program(SLICT_NPM_EXECUTABLE npm)
if(SLICT_NODE_EXECUTABLE AND SLICT_NPM_EXECUTABLE AND (NOT SLICT_TEST_DIRS OR "io_ros2" IN_LIST SLICT_TEST_DIRS))
  target_compile_definitions(test_dds_record PRIVATE
    SLICT_NODE_EXECUTABLE="${SLICT_NODE_EXECUTABLE}"
    SLICT_NODE_PATH="${CMAKE_BINARY_DIR}/npm/node_modules"
    SLICT_RECORD_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_dds_record slict_test_npm)
endif()

# DDS Security: slict_security's files (checked with openssl) and secured component executables, with
# security_probe processes as the participants without credentials or with another CA's certificate.
add_executable(security_probe security_probe.cpp)
target_link_libraries(security_probe PRIVATE slict_dds)
slict_set_warnings(security_probe)
slict_dds_process_test(test_dds_security test_security.cpp)
target_compile_definitions(test_dds_security PRIVATE SLICT_SECURITY_PROBE_BIN="$<TARGET_FILE:security_probe>"
  SLICT_RECORD_BIN="$<TARGET_FILE:slict_record>" SLICT_MAP_CLIENT_BIN="$<TARGET_FILE:slict_map_client>")
add_dependencies(test_dds_security security_probe slict_record slict_map_client)

# Several robots on one map: two slict_play + two slict_odometry + slict_map_server + slict_loop_server, and
# map queries while the robots run.
slict_dds_process_test(test_dds_fleet test_fleet.cpp)
target_link_libraries(test_dds_fleet PRIVATE slict_mapping_io slict_app slict_cli)

# Sensor faults (slict_play --fault) into slict_odometry and a slict_map_server with a store: each counted and
# reported, nothing lost up to the store (domain offsets 10 to 13 and 18).
slict_dds_process_test(test_dds_faults test_faults.cpp)
target_link_libraries(test_dds_faults PRIVATE slict_mapping_io)

# dds::CdrSample and encode_cdr (the DDS fuzzers' decoding) with the fuzzers' findings and seeds.
slict_test(test_dds_cdr_sample SOURCES test_cdr_sample.cpp DEPS slict_dds LABELS dds)
# The bounded-allocation tests answer an association request with the map server's own handler.
target_link_libraries(test_dds_cdr_sample PRIVATE slict_map_server_node)
target_include_directories(test_dds_cdr_sample PRIVATE ${CMAKE_SOURCE_DIR}/mapping/node/src)

# slict_map_client's reply readers (fuzz_map_replies' findings): no DDS traffic, the readers only.
slict_test(test_map_client_replies SOURCES test_map_client_replies.cpp DEPS slict_map_client_lib LABELS dds)
target_include_directories(test_map_client_replies PRIVATE ${CMAKE_SOURCE_DIR}/tools/nodes/src)
