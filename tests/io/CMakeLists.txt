wavamr_add_test(test_io wavamr::io)
# The command-line checks (exit status, no partial output) run the tool.
add_dependencies(test_io wavamr)
