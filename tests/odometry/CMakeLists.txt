slict_test(test_odometry_factors
  SOURCES test_preintegration.cpp test_factors.cpp test_marginalization.cpp
  DEPS slict_odometry)
# Degenerate geometry: the detector and the projected factor (private header of odometry/src).
slict_test(test_degeneracy SOURCES test_degeneracy.cpp DEPS slict_odometry)
target_include_directories(test_degeneracy PRIVATE ${CMAKE_SOURCE_DIR}/odometry/src)
# Degenerate geometry end to end on short slict_sim sequences (corridor: reported and handled; urban: not).
find_package(nlohmann_json REQUIRED)
slict_test(test_degeneracy_sim SOURCES test_degeneracy_sim.cpp DEPS slict_offline_lib slict_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_degeneracy_sim PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_degeneracy_sim slict_sim)
# Initialisation from the IMU: the still span and the accuracy of gravity and gyro bias (private header).
slict_test(test_initialization SOURCES test_initialization.cpp DEPS slict_odometry)
target_include_directories(test_initialization PRIVATE ${CMAKE_SOURCE_DIR}/odometry/src)
# The estimator's initialisation buffer on synthetic scans of a room.
slict_test(test_estimator_init SOURCES test_estimator_init.cpp DEPS slict_odometry)
