# The fuzzers' property checks, compiled into a normal test that replays every kept input.
flinq_add_test(fuzz_replay_test
  replay_test.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/scenario_loader_target.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/random_game_target.cpp
)
target_include_directories(fuzz_replay_test PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_link_libraries(fuzz_replay_test PRIVATE nlohmann_json::nlohmann_json)
