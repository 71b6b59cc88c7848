slict_test(test_mapping
  SOURCES test_surfel_math.cpp test_surfel_map.cpp test_association.cpp test_snapshot.cpp
  DEPS slict_mapping)
