# Issue 14: bad inputs through every subcommand of the built CLI (one error line, exit 1).
samfov_add_test(cli_inputs_test SOURCES cli_inputs_test.cpp TIMEOUT 300)
add_dependencies(cli_inputs_test samfov)
